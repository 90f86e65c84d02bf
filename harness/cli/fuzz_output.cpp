#include "cli/fuzz_output.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"
#include "model/case_writer.hpp"
#include "report/report.hpp"

namespace asb::cli {
namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json counts_json(const fuzz::CaseCounts& n) {
    return {{"instances", n.instances}, {"blases", n.blases},   {"geometries", n.geometries},
            {"primitives", n.primitives}, {"batches", n.batches}, {"rays", n.rays}};
}

std::string counts_text(const fuzz::CaseCounts& n) {
    return std::to_string(n.instances) + " inst, " + std::to_string(n.primitives) + " prim, " + std::to_string(n.rays) +
           " rays";
}

std::string features_text(const std::set<std::string>& features) {
    std::string text;
    for (const auto& f : features) text += (text.empty() ? "" : " ") + f;
    return text;
}

}  // namespace

std::string finding_file_name(size_t index, const fuzz::Finding& f) {
    return std::to_string(index + 1) + "-seed-" + std::to_string(f.seed) + ".json";
}

std::string reproducer_text(const FuzzReport& report, const fuzz::Finding& f) {
    model::Case c = f.reproducer;
    c.description = "Found by asbench fuzz (" + report.command_line + ", case seed " + std::to_string(f.seed) + ") on " +
                    report.device.name + " " + report.device.driver_version + ": " + to_string(f.signature.symptom) +
                    ". The shrunk case needs: " + features_text(fuzz::distinctive_features(f.signature.features)) +
                    ". Shrunk from " + counts_text(f.before) + " to " + counts_text(f.after) + " (" +
                    std::to_string(f.shrink.candidates_judged) + " candidates judged). " +
                    (f.known_as ? "Known: the baseline's expected failure " + *f.known_as + "."
                                : "Not one of the baseline's expected failures.");
    return model::case_to_json_text(c);
}

void write_fuzz_outputs(const fs::path& out, const FuzzReport& report) {
    const auto& campaign = report.campaign;
    nlohmann::ordered_json findings = nlohmann::ordered_json::array();
    std::string md = "# asbench fuzz, seed " + std::to_string(report.seed) + "\n\n`" + report.command_line + "` on " +
                     report.device.name + " " + report.device.driver_version + ", started " + report.started_utc +
                     ".\n\n" + std::to_string(campaign.cases_run) + " cases (" + std::to_string(campaign.cases_failed) +
                     " failed, " + std::to_string(campaign.cases_skipped) + " skipped), " +
                     std::to_string(campaign.rays_checked) + " rays checked, " +
                     std::to_string(campaign.findings.size()) + " distinct signature(s) in " +
                     std::to_string(campaign.seconds) + " s" + (campaign.complete ? "" : " (interrupted)") +
                     "; cases with a validation message: " + std::to_string(report.validation_cases) + ". " +
                     report.known_note + ".\n\n| # | signature | seed | found after | before | after | candidates | known |\n"
                     "|---|---|---|---|---|---|---|---|\n";
    result::RunResult run;
    run.run_id = "fuzz-" + std::to_string(report.seed);
    run.started_utc = report.started_utc;
    run.duration_seconds = campaign.seconds;
    run.complete = campaign.complete;
    run.command_line = report.command_line;
    run.device = report.device;
    for (size_t i = 0; i < campaign.findings.size(); ++i) {
        const auto& f = campaign.findings[i];
        const std::string file = "findings/" + finding_file_name(i, f);
        io::write_file_atomically(out / file, reproducer_text(report, f));
        const auto& s = f.signature.symptom;
        findings.push_back({
            {"file", file},
            {"signature",
             {{"verdict", s.verdict}, {"rule", s.rule}, {"stage", s.stage}, {"field", s.field}, {"outcome", s.outcome},
              {"api", s.api}, {"features", f.signature.features}}},
            {"seed", f.seed},
            {"known_as", f.known_as ? nlohmann::ordered_json(*f.known_as) : nlohmann::ordered_json(nullptr)},
            {"found_after_seconds", f.found_after_seconds},
            {"cases_before", f.cases_before},
            {"shrink_seconds", f.shrink_seconds},
            {"candidates_judged", f.shrink.candidates_judged},
            {"judge_calls", f.shrink.judge_calls},
            {"steps_taken", f.shrink.steps_taken},
            {"shrink_budget_exhausted", f.shrink.budget_exhausted},
            {"before", counts_json(f.before)},
            {"after", counts_json(f.after)},
            {"reproducer_verdict", std::string(result::to_string(f.reproducer_result.verdict))},
            {"reproduced", fuzz::shows(f.reproducer_result, s)},
            {"occurrences", f.occurrences},
            {"seeds", f.seeds},
        });
        char found[32];
        std::snprintf(found, sizeof found, "%.1f s", f.found_after_seconds);
        md += "| " + std::to_string(i + 1) + " | " + to_string(f.signature) + " | " + std::to_string(f.seed) + " | " +
              found + " (" + std::to_string(f.cases_before) + " cases) | " + counts_text(f.before) + " | " +
              counts_text(f.after) + " | " + std::to_string(f.shrink.candidates_judged) + " | " +
              (f.known_as ? *f.known_as : "new") + " |\n";
        auto reproducer = f.reproducer_result;
        reproducer.name = f.reproducer.name;
        run.cases.push_back(std::move(reproducer));
    }
    nlohmann::ordered_json known = nlohmann::ordered_json::array();
    for (const auto& k : report.known) {
        nlohmann::ordered_json symptoms = nlohmann::ordered_json::array();
        for (const auto& s : k.symptoms) symptoms.push_back(to_string(s));
        known.push_back({{"case", k.case_name}, {"symptoms", symptoms}});
    }
    const nlohmann::ordered_json summary = {
        {"format", "asbench-fuzz"},
        {"seed", report.seed},
        {"command_line", report.command_line},
        {"device", {{"name", report.device.name}, {"driver_version", report.device.driver_version},
                    {"baseline_key", report.device.baseline_key}}},
        {"started_utc", report.started_utc},
        {"seconds", campaign.seconds},
        {"complete", campaign.complete},
        {"cases_run", campaign.cases_run},
        {"cases_failed", campaign.cases_failed},
        {"cases_skipped", campaign.cases_skipped},
        {"rays_checked", campaign.rays_checked},
        {"cases_with_validation_messages", report.validation_cases},
        {"validation_examples", report.validation_examples},
        {"known_note", report.known_note},
        {"known", known},
        {"findings", findings},
    };
    io::write_file_atomically(out / "fuzz.json", summary.dump(2) + "\n");
    io::write_file_atomically(out / "fuzz.md", md);
    report::write_report_files(out, run);
}

void print_fuzz_summary(const fs::path& out, const FuzzReport& report) {
    const auto& c = report.campaign;
    size_t fresh = 0;
    for (const auto& f : c.findings) fresh += !f.known_as;
    std::printf("asbench fuzz: %llu cases, %llu failed, %llu skipped, %llu rays checked in %.1f s; %zu signature(s): "
                "%zu new, %zu known\n",
                static_cast<unsigned long long>(c.cases_run), static_cast<unsigned long long>(c.cases_failed),
                static_cast<unsigned long long>(c.cases_skipped), static_cast<unsigned long long>(c.rays_checked),
                c.seconds, c.findings.size(), fresh, c.findings.size() - fresh);
    for (size_t i = 0; i < c.findings.size(); ++i) {
        const auto& f = c.findings[i];
        std::printf("  %s %s\n    %s -> %s, first after %.1f s, %s\n", f.known_as ? "known" : "NEW  ",
                    to_string(f.signature).c_str(), counts_text(f.before).c_str(), counts_text(f.after).c_str(),
                    f.found_after_seconds, (out / "findings" / finding_file_name(i, f)).c_str());
    }
    std::printf("asbench fuzz: %s (fuzz.json, fuzz.md, results.json, report.html)\n", out.c_str());
}

}  // namespace asb::cli
