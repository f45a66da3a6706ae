#pragma once
// Python progress callbacks for C++ code that runs with the GIL released: the GIL is taken for
// the call, and Ctrl-C (a pending KeyboardInterrupt) ends the run by raising through it.
#include <pybind11/pybind11.h>

#include <utility>

namespace mccd::py_progress {

namespace py = pybind11;

/// Calls `callback(args...)` (skipped when it is None) with the GIL held; returns its result.
template <class... Args>
py::object call(const py::object& callback, Args&&... args) {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (callback.is_none()) return py::none();
  return callback(std::forward<Args>(args)...);
}

/// The planners' contract: a callback returning False stops the run; None or True goes on.
inline bool keep_going(const py::object& answer) { return answer.is_none() || answer.cast<bool>(); }

}  // namespace mccd::py_progress
