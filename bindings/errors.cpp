#include <pybind11/pybind11.h>

#include "mccd/core/errors.hpp"

namespace py = pybind11;

void bind_errors(py::module_& m) {
  // Registered base first: pybind11 tries the most recently registered translator first, so
  // the derived types below win for their own exceptions.
  static py::exception<mccd::Error> base(m, "MccdError", PyExc_Exception);
  base.doc() = "Base of every error mccd raises on purpose.";
  const py::object value_bases = py::make_tuple(base, py::handle(PyExc_ValueError));
  const py::object runtime_bases = py::make_tuple(base, py::handle(PyExc_RuntimeError));
  py::register_exception<mccd::InvalidInputError>(m, "InvalidInputError", value_bases);
  py::register_exception<mccd::NumericalError>(m, "NumericalError", runtime_bases);
  py::register_exception<mccd::NotAvailableError>(m, "NotAvailableError", runtime_bases);
}
