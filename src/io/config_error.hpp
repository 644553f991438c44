// ConfigError: the one type of user error in a configuration or scene file, or in a
// --set override (bad syntax, unknown key, wrong type, value out of range). apps/ catches
// it and exits with status 2; its message names the file or override, the line and the key.
#pragma once

#include <polydem/error.hpp>

#include <stdexcept>

namespace polydem {

/// A user error in a configuration: bad syntax, unknown key, wrong type, bad value.
class ConfigError : public UserError {
 public:
  using UserError::UserError;
};

}  // namespace polydem
