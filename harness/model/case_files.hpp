// Where case files are: every .json under a folder, in name order, except cases/schema.json and
// folders named "scenes", which hold pieces that cases include rather than cases.
#pragma once

#include <filesystem>
#include <vector>

namespace asb::model {

std::vector<std::filesystem::path> discover_case_files(const std::filesystem::path& folder);

}  // namespace asb::model
