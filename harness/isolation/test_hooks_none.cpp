// The shipped binary's test hooks: none.
#include "isolation/test_hooks.hpp"

namespace asb::isolation {

TestHooks test_hooks() {
    return {};
}

}  // namespace asb::isolation
