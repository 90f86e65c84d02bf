// libFuzzer target: any byte string given to the case loader yields a model or diagnostics,
// never a crash, a hang or an exception; a loaded model writes back to text that loads again.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "model/case_loader.hpp"
#include "model/case_writer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    // A base folder without files: includes fail cleanly instead of reading the disk.
    const auto result = asb::model::load_case_text(text, "fuzz.json", "/nonexistent-asbench-fuzz");
    if (result.value.has_value() != result.errors.empty()) std::abort();
    for (const auto& d : result.errors) (void)asb::model::format_diagnostic(d);
    if (result.value) {
        const auto again = asb::model::load_case_text(asb::model::case_to_json_text(*result.value),
                                                      "fuzz.json", "/nonexistent-asbench-fuzz");
        if (!again.value) std::abort();
    }
    return 0;
}
