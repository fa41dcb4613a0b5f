// Exception types of apnav. Every user-facing failure is one of these, carrying a message that
// names the file, key or library at fault and what was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace apnav {

/// Base of every apnav error; `what()` is the complete, user-readable message.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  ~Error() override;
};

/// A scenario or plugin configuration is malformed (parse error, unknown key, wrong type, bound).
class ConfigError : public Error {
 public:
  using Error::Error;
  ~ConfigError() override;
};

/// A plugin library could not be loaded, or a plugin could not be found or created.
class PluginError : public Error {
 public:
  using Error::Error;
  ~PluginError() override;
};

/// A robot (URDF) or world (mesh, scene) file is missing, corrupt or physically invalid.
class ModelError : public Error {
 public:
  using Error::Error;
  ~ModelError() override;
};

}  // namespace apnav
