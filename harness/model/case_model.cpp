#include "model/case_model.hpp"

#include "model/load_tables.hpp"

namespace asb::model {

std::string_view to_string(Tier tier) {
    return name_of(tier_names, static_cast<uint32_t>(tier));
}

std::string_view to_string(Feature feature) {
    return name_of(feature_names, static_cast<uint32_t>(feature));
}

std::string_view to_string(Api api) {
    return name_of(api_names, static_cast<uint32_t>(api));
}

}  // namespace asb::model
