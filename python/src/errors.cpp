#include "errors.hpp"

#include "io/config_error.hpp"
#include "io/files.hpp"
#include "world/byte_stream.hpp"

#include <polydem/error.hpp>

#include <exception>

namespace py = pybind11;

namespace polydem::python {
namespace {

// The classes live as long as the interpreter: the module holds them.
PyObject* errorClass = nullptr;
PyObject* configErrorClass = nullptr;
PyObject* fileErrorClass = nullptr;
PyObject* blowUpErrorClass = nullptr;
PyObject* runErrorClass = nullptr;

PyObject* newClass(py::module_& module, const char* name, PyObject* builtin, const char* doc) {
  const std::string qualified = std::string("polydem.") + name;
  py::tuple bases = errorClass == nullptr ? py::make_tuple(py::handle(builtin))
                                          : py::make_tuple(py::handle(errorClass), py::handle(builtin));
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  module.add_object(name, py::handle(type));  // the module keeps a reference of its own
  return type;
}

}  // namespace

void registerErrors(py::module_& module) {
  errorClass = newClass(module, "Error", PyExc_Exception, "Any error polydem reports.");
  configErrorClass =
      newClass(module, "ConfigError", PyExc_ValueError,
               "A configuration, scene or override that cannot be used as given; the message "
               "names the file, the line, the key and, for an unknown key, the nearest known one.");
  fileErrorClass = newClass(module, "FileError", PyExc_OSError,
                            "A missing, unreadable or damaged file (a checkpoint, a state, a table).");
  blowUpErrorClass =
      newClass(module, "BlowUpError", PyExc_RuntimeError,
               "A numerical blow-up; attributes step, time, what, setting, setting_value, reason, "
               "suggested_value and changeable_on_resume give the diagnosis.");
  runErrorClass = newClass(module, "RunError", PyExc_RuntimeError,
                           "A run that could not go on: held at an unsettled bed, or a file that could not "
                           "be written; its last checkpoint is kept.");
  py::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const ConfigError& e) {
      PyErr_SetString(configErrorClass, e.what());
    } catch (const FileError& e) {
      PyErr_SetString(fileErrorClass, e.what());
    } catch (const FormatError& e) {
      PyErr_SetString(fileErrorClass, e.what());
    } catch (const UserError& e) {
      PyErr_SetString(configErrorClass, e.what());
    } catch (const RunFailure& e) {
      PyErr_SetString(runErrorClass, e.what());
    }
  });
}

void throwBlowUp(const BlowUp& blowUp, const std::string& message) {
  py::object error =
      py::reinterpret_steal<py::object>(PyObject_CallFunction(blowUpErrorClass, "s", message.c_str()));
  if (!error) throw py::error_already_set();
  error.attr("step") = blowUp.step;
  error.attr("time") = blowUp.time;
  error.attr("what") = blowUp.what;
  error.attr("setting") = blowUp.setting;
  error.attr("setting_value") = blowUp.settingValue;
  error.attr("reason") = blowUp.reason;
  error.attr("suggested_value") = blowUp.suggestedValue;
  error.attr("changeable_on_resume") = blowUp.changeableOnResume;
  PyErr_SetObject(blowUpErrorClass, error.ptr());
  throw py::error_already_set();
}

void throwRunError(const std::string& message) {
  PyErr_SetString(runErrorClass, message.c_str());
  throw py::error_already_set();
}

}  // namespace polydem::python
