// A device identity's JSON fields (io/json_fields.hpp), for results.json and the baselines alike
// (the baseline key is the results' own member, added there). No JSON library: a description only
// names the fields.
#pragma once

#include "result/run_result.hpp"

namespace asb::result {

template <class V>
void describe(V& v, DeviceIdentity& device) {
    v.field("name", device.name);
    v.field("driver_name", device.driver_name);
    v.field("driver_info", device.driver_info);
    v.field("driver_version", device.driver_version);
    v.field("vendor_id", device.vendor_id);
    v.field("device_id", device.device_id);
    v.field("api_version", device.api_version);
    v.field("driver_uuid", device.driver_uuid);
}

}  // namespace asb::result
