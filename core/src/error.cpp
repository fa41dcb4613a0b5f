#include "apnav/error.hpp"

namespace apnav {
// Out-of-line destructors anchor the vtables and type_info in libapnav_core, so exceptions thrown
// in a plugin library are caught by type in the host.
Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::~Error() = default;
ConfigError::~ConfigError() = default;
PluginError::~PluginError() = default;
ModelError::~ModelError() = default;
}  // namespace apnav
