// Every diagnostic of a load, formatted as the CLI prints them, one per line: what the model
// tests match their expected messages against.
#pragma once

#include <string>

#include "model/case_loader.hpp"

inline std::string all_messages(const asb::model::LoadResult& result) {
    std::string out;
    for (const auto& d : result.errors) out += asb::model::format_diagnostic(d) + "\n";
    return out;
}
