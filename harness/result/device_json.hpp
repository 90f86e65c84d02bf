// A device identity's fields as one JSON object, for results.json and the baselines alike (the
// baseline key is the results' own member, added there). Header only and generic in the JSON
// type, so asb_result needs no JSON library (as io/json_double.hpp).
#pragma once

#include "result/run_result.hpp"

namespace asb::result {

template <typename Json>
Json device_identity_to_json(const DeviceIdentity& device) {
    return Json{{"name", device.name},
                {"driver_name", device.driver_name},
                {"driver_info", device.driver_info},
                {"driver_version", device.driver_version},
                {"vendor_id", device.vendor_id},
                {"device_id", device.device_id},
                {"api_version", device.api_version},
                {"driver_uuid", device.driver_uuid}};
}

}  // namespace asb::result
