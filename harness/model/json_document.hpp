// The position-tracking JSON reader is the JSON layer's (io/json_document.hpp); this keeps its
// old name, which tests/model/test_json_document.cpp uses.
#pragma once

#include "io/json_document.hpp"

namespace asb::model {
namespace json = io::json;
}  // namespace asb::model
