// The fp32 boxes of the reference's BVH. Internal to asb_reference.
#pragma once

namespace asb::reference {

// An axis-aligned box in fp32 that contains the double box it was made from.
struct BoxF {
    float lo[3], hi[3];
};
BoxF outward_box(const double lo[3], const double hi[3]);

}  // namespace asb::reference
