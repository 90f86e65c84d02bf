// model::Case -> case JSON text. Loading the text again gives an equal model (with no include:
// everything, defaults included, is written out explicitly).
#pragma once

#include <string>

#include "model/case_model.hpp"

namespace asb::model {

std::string case_to_json_text(const Case& c);

}  // namespace asb::model
