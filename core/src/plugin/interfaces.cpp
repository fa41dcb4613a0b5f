// Out-of-line destructors of the plugin interfaces: they anchor each interface's type_info in
// libapnav_core, so the host's dynamic_cast recognises objects created inside plugin libraries.
#include "apnav/plugin/policy.hpp"

namespace apnav {
Policy::~Policy() = default;
}  // namespace apnav
