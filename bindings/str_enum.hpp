#pragma once
// mccd's named C++ enums (core/enum_names.hpp) as Python enum.StrEnum classes: a member is a str
// ("solved" == PlanStatus.SOLVED), so results compare with plain strings and serialise to JSON as
// themselves. Arguments accept any of the names (a member or a plain str); a name that is not one
// raises InvalidInputError (UnknownName) listing them, and so does calling the class with one
// (CostKind("p44")). Every binding file includes this header (through conversions.hpp), so the
// casters below are the same in all of them.
#include <pybind11/pybind11.h>

#include <cctype>
#include <deque>
#include <string>
#include <vector>

#include "mccd/core/errors.hpp"
#include "mccd/planning/ompl_planner.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/safety_problem.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd::py_enum {

namespace py = pybind11;

/// The members of E's Python class, in EnumNames<E>::items order (filled by bind<E>). Leaked on
/// purpose: they live as long as the module.
template <class E>
std::vector<PyObject*>& members() {
  static auto* list = new std::vector<PyObject*>();
  return *list;
}

/// The Python name of E's class (set by bind<E>).
template <class E>
std::string& class_name() {
  static auto* name = new std::string();
  return *name;
}

/// The Python identifier of a value: "no_solution" -> NO_SOLUTION, "not-hurwitz" -> NOT_HURWITZ,
/// "" -> NONE.
inline std::string member_name(const std::string& value) {
  if (value.empty()) return "NONE";
  std::string out;
  for (char c : value) out += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::toupper(c)) : '_';
  return out;
}

/// Creates the StrEnum class `name` in `m` from EnumNames<E>.
template <class E>
void bind(py::module_& m, const char* name, const char* doc) {
  py::list items;
  for (const auto& [value, text] : EnumNames<E>::items) items.append(py::make_tuple(member_name(text), text));
  py::object cls = py::module_::import("enum").attr("StrEnum")(name, items, py::arg("module") = m.attr("__name__"));
  cls.attr("__doc__") = doc;
  // CostKind("p44"): InvalidInputError naming the names, like an argument, instead of enum's ValueError.
  cls.attr("_missing_") =
      py::module_::import("builtins")
          .attr("classmethod")(py::cpp_function(
              [](const py::handle&, const py::handle& value) -> py::object {
                parse_enum<E>(py::str(value).cast<std::string>(), "");  // throws: `value` is not a name
                return py::none();
              },
              py::arg("cls"), py::arg("value")));
  m.attr(name) = cls;
  class_name<E>() = name;
  for (const auto& item : EnumNames<E>::items) members<E>().push_back(cls(item.second).release().ptr());
}

/// A keyword argument whose default is `value`, shown in signatures (and stubs) as Class.MEMBER.
template <class E>
py::arg_v arg(const char* name, E value) {
  // arg_v keeps the pointer until the function is defined: the text must outlive this call.
  static auto* texts = new std::deque<std::string>();
  texts->push_back(class_name<E>() + "." + member_name(to_string(value)));
  return py::arg_v(name, value, texts->back().c_str());
}

/// A new reference to the member of `value`.
template <class E>
py::handle cast(E value) {
  const auto& items = EnumNames<E>::items;
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].first == value && i < members<E>().size()) return py::handle(members<E>()[i]).inc_ref();
  throw std::logic_error(std::string("mccd: enum ") + EnumNames<E>::what + " is not bound");
}

/// Loads a str (a member, or a plain string naming one) into `value`; false for a non-str.
template <class E>
bool load(py::handle src, E& value) {
  if (!src || !PyUnicode_Check(src.ptr())) return false;
  value = parse_enum<E>(src.cast<std::string>(), "");  // the argument's name is not known here
  return true;
}

}  // namespace mccd::py_enum

#define MCCD_STR_ENUM_CASTER(ENUM, PY_NAME)                                                        \
  namespace pybind11::detail {                                                                     \
  template <>                                                                                      \
  struct type_caster<ENUM> {                                                                       \
    PYBIND11_TYPE_CASTER(ENUM, io_name("str", "mccd._core." PY_NAME));                             \
    bool load(handle src, bool) { return mccd::py_enum::load(src, value); }                        \
    static handle cast(ENUM src, return_value_policy, handle) { return mccd::py_enum::cast(src); } \
  };                                                                                               \
  }

MCCD_STR_ENUM_CASTER(mccd::ErrorCode, "ErrorCode")
MCCD_STR_ENUM_CASTER(mccd::PlanStatus, "PlanStatus")
MCCD_STR_ENUM_CASTER(mccd::CostKind, "CostKind")
MCCD_STR_ENUM_CASTER(mccd::HeuristicKind, "HeuristicKind")
MCCD_STR_ENUM_CASTER(mccd::DiagnosisReason, "DiagnosisReason")
MCCD_STR_ENUM_CASTER(mccd::CheckMode, "CheckMode")
MCCD_STR_ENUM_CASTER(mccd::ConditionKind, "ConditionKind")
MCCD_STR_ENUM_CASTER(mccd::OmplPlanner, "OmplPlanner")
MCCD_STR_ENUM_CASTER(mccd::OmplSampler, "OmplSampler")
