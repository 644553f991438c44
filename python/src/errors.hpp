// polydem's errors as Python exceptions, each a subclass of polydem.Error and of the
// built-in exception a Python user would catch for it:
//   ConfigError  (ValueError)    bad configuration, scene or override: the command line's message
//   FileError    (OSError)       a missing, unreadable or damaged file
//   BlowUpError  (RuntimeError)  a numerical blow-up, with its diagnosis as attributes
//   RunError     (RuntimeError)  a run that could not go on (held, a file that could not be written)
// Every C++ exception is translated, so a bad input never takes the interpreter down.
#pragma once

#include "scenario/blow_up.hpp"

#include <pybind11/pybind11.h>

#include <string>

namespace polydem::python {

/// Creates the exception classes in `module` and registers the translation.
void registerErrors(pybind11::module_& module);

/// Raises BlowUpError with `message` and the fields of `blowUp` as attributes (step,
/// time, what, setting, setting_value, reason, suggested_value, changeable_on_resume).
[[noreturn]] void throwBlowUp(const BlowUp& blowUp, const std::string& message);
/// Raises RunError with `message`.
[[noreturn]] void throwRunError(const std::string& message);

}  // namespace polydem::python
