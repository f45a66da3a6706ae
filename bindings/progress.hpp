#pragma once
// Python progress callbacks for C++ code that runs with the GIL released. Everything that touches
// a Python object (the call, reading its answer, dropping the answer's reference) happens while
// the GIL is held; Ctrl-C (a pending KeyboardInterrupt) ends the run by raising through it.
#include <pybind11/pybind11.h>

#include <utility>

namespace mccd::py_progress {

namespace py = pybind11;

/// Needs the GIL: raises a pending KeyboardInterrupt (Ctrl-C) as py::error_already_set.
inline void raise_pending_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

/// For runs without a callback: only the signal check (no Python object is touched).
inline bool keep_going() {
  py::gil_scoped_acquire gil;
  raise_pending_signals();
  return true;
}

/// Calls `callback(args...)` (only the signal check when it is None) with the GIL held. Returns
/// the planners' contract: False (any falsy answer but None) stops the run; None or truthy goes
/// on. An exception raised by the callback or by the answer's __bool__ propagates.
template <class... Args>
bool keep_going(const py::object& callback, Args&&... args) {
  py::gil_scoped_acquire gil;
  raise_pending_signals();
  if (callback.is_none()) return true;
  const py::object answer = callback(std::forward<Args>(args)...);
  if (answer.is_none()) return true;
  const int truth = PyObject_IsTrue(answer.ptr());
  if (truth < 0) throw py::error_already_set();
  return truth == 1;
}

/// Calls `callback(args...)` for its side effect only (see keep_going).
template <class... Args>
void notify(const py::object& callback, Args&&... args) {
  keep_going(callback, std::forward<Args>(args)...);
}

}  // namespace mccd::py_progress
