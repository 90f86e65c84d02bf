// The position-tracking JSON reader is the JSON layer's (io/json_document.hpp); the model stage
// keeps its old name for it.
#pragma once

#include "io/json_document.hpp"

namespace asb::model {
namespace json = io::json;
}  // namespace asb::model
