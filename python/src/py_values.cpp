// Python values to C++ values and back: see py_values.hpp.
#include "py_values.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace py = pybind11;
using namespace pybind11::literals;

namespace ramppi::python {

namespace {

// numpy, imported once (leaked: it outlives the interpreter's finalisation of statics).
py::handle numpy() {
  static PyObject* np = py::module_::import("numpy").release().ptr();
  return np;
}

}  // namespace

void init_numpy_statics() {
  numpy();
  py::detail::npy_api::get();
}

namespace {

std::string shape_text(const Shape& s) {
  std::string out = "(";
  for (size_t i = 0; i < s.size(); ++i)
    out += (i ? ", " : "") + (s[i] < 0 ? std::string("any") : fmt::format("{}", s[i]));
  return out + (s.size() == 1 ? ",)" : ")");
}

std::string type_name(py::handle v) { return Py_TYPE(v.ptr())->tp_name; }

// "an array of dtype int64" where the value has a numpy dtype (read as Python attributes).
std::string array_text(py::handle v, const char* format) {
  if (py::hasattr(v, "dtype"))
    return fmt::format("a {} of dtype {}", type_name(v),
                       py::str(v.attr("dtype")).cast<std::string>());
  return fmt::format("a {} of format '{}'", type_name(v), format ? format : "?");
}

[[noreturn]] void type_error(const Expect& e, const std::string& got) {
  throw py::type_error(fmt::format("{} is {}; expected {}", e.what, got, e.expected));
}

// A buffer of the value (PyBUF_RECORDS_RO: format, shape, strides), released on destruction.
struct Buffer {
  Py_buffer view{};
  bool held = false;
  explicit Buffer(py::handle v) {
    if (PyObject_GetBuffer(v.ptr(), &view, PyBUF_RECORDS_RO) == 0) held = true;
    else
      PyErr_Clear();
  }
  ~Buffer() {
    if (held) PyBuffer_Release(&view);
  }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
};

enum class Kind { native_f32, native_f64, real, integer, complex, other };

// The element kind of a PEP 3118 format ("f", "<d", ">f", "Zd", "q", "O", "3w", ...).
Kind kind_of(const char* format, py::ssize_t itemsize) {
  if (!format) return Kind::other;
  const char* f = format;
  bool native = true;
  if (*f == '@' || *f == '=') ++f;
  else if (*f == '<' || *f == '>' || *f == '!') {
    const bool little = *f == '<';
    native = little == (std::endian::native == std::endian::little);
    ++f;
  }
  if (f[0] == '\0' || f[1] != '\0') return f[0] == 'Z' ? Kind::complex : Kind::other;
  switch (f[0]) {
    case 'f': return native && itemsize == 4 ? Kind::native_f32 : Kind::real;
    case 'd': return native && itemsize == 8 ? Kind::native_f64 : Kind::real;
    case 'e':
    case 'g': return Kind::real;
    case 'b':
    case 'B':
    case 'h':
    case 'H':
    case 'i':
    case 'I':
    case 'l':
    case 'L':
    case 'q':
    case 'Q':
    case 'n':
    case 'N':
    case '?': return Kind::integer;
    default: return Kind::other;
  }
}

bool shape_ok(const Shape& got, const std::vector<Shape>& accepted) {
  if (accepted.empty()) return true;
  for (const Shape& a : accepted) {
    if (a.size() != got.size()) continue;
    bool ok = true;
    for (size_t i = 0; i < a.size(); ++i) ok = ok && (a[i] < 0 || a[i] == got[i]);
    if (ok) return true;
  }
  return false;
}

// Copies the buffer's elements (of type T) in C order into out, following its strides.
template <class T>
void copy_strided(const Py_buffer& b, std::vector<float>& out) {
  const int nd = b.ndim;
  size_t n = 1;
  for (int i = 0; i < nd; ++i) n *= static_cast<size_t>(b.shape[i]);
  out.resize(n);
  if (n == 0) return;
  const char* base = static_cast<const char*>(b.buf);
  std::vector<py::ssize_t> idx(static_cast<size_t>(nd), 0);
  for (size_t k = 0; k < n; ++k) {
    py::ssize_t off = 0;
    for (int i = 0; i < nd; ++i) off += idx[i] * (b.strides ? b.strides[i] : 0);
    T v;
    std::memcpy(&v, base + off, sizeof(T));
    out[k] = static_cast<float>(v);
    for (int i = nd - 1; i >= 0; --i) {
      if (++idx[i] < b.shape[i]) break;
      idx[i] = 0;
    }
  }
}

}  // namespace

std::vector<float> float_values(py::handle value, const Expect& e, Shape* shape_out) {
  if (value.is_none()) type_error(e, "None");
  if (PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr()))
    type_error(e, fmt::format("a {} ({})", type_name(value), py::repr(value).cast<std::string>()));
  if (PyComplex_Check(value.ptr())) type_error(e, "a complex number");
  py::object held = py::reinterpret_borrow<py::object>(value);
  if (!PyObject_CheckBuffer(value.ptr())) {
    try {
      held = numpy().attr("asarray")(value);
    } catch (py::error_already_set& err) {
      type_error(e, fmt::format("a {}, not numbers ({})", type_name(value), err.what()));
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    Buffer b(held);
    if (!b.held) type_error(e, fmt::format("a {}, not an array of numbers", type_name(value)));
    Shape shape(b.view.shape, b.view.shape + b.view.ndim);
    const Kind k = kind_of(b.view.format, b.view.itemsize);
    if (k == Kind::complex || k == Kind::other || (k == Kind::integer && e.floating))
      type_error(e, array_text(held, b.view.format));
    if (!shape_ok(shape, e.shapes)) {
      std::string accepted;
      for (const Shape& s : e.shapes) accepted += (accepted.empty() ? "" : " or ") + shape_text(s);
      throw py::value_error(fmt::format("{} is shaped {}; expected {}: {}", e.what,
                                        shape_text(shape), accepted, e.expected));
    }
    if (k == Kind::real || k == Kind::integer) {
      // numpy converts the values (byte order, width); then the native float64 is read.
      held = numpy().attr("asarray")(held, "dtype"_a = "float64");
      continue;
    }
    std::vector<float> out;
    if (k == Kind::native_f32) copy_strided<float>(b.view, out);
    else
      copy_strided<double>(b.view, out);
    if (e.finite)
      for (size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i]))
          throw py::value_error(
              fmt::format("{}: value {} is {}; expected finite numbers", e.what, i, out[i]));
    if (shape_out) *shape_out = std::move(shape);
    return out;
  }
  type_error(e, "not convertible to float64");
}

double real_number(py::handle value, const std::string& what, const std::string& expected) {
  if (PyFloat_CheckExact(value.ptr())) return PyFloat_AsDouble(value.ptr());
  Expect e{what, {{}, {1}}, expected};
  Shape s;
  auto v = float_values(value, e, &s);
  if (PyLong_Check(value.ptr())) {
    // A Python int past float's range has no float value: say so rather than read inf.
    const double d = PyLong_AsDouble(value.ptr());
    if (d == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(
          fmt::format("{} is an int too large for a float; expected {}", what, expected));
    }
  }
  return v[0];
}

long long integer_in(py::handle value, const std::string& what, long long lo, long long hi) {
  if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
    throw py::type_error(fmt::format("{} is {} ({}); expected an integer", what, type_name(value),
                                     py::repr(value).cast<std::string>()));
  py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!i) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi)
    throw py::value_error(fmt::format("{} is {}; expected an integer in [{}, {}]", what,
                                      py::str(i).cast<std::string>(), lo, hi));
  return v;
}

py::array_t<float> float_array(std::vector<float>&& v, const Shape& shape) {
  auto* p = new std::vector<float>(std::move(v));
  py::capsule cap(p, [](void* q) { delete static_cast<std::vector<float>*>(q); });
  Shape strides(shape.size());
  py::ssize_t s = sizeof(float);
  for (size_t i = shape.size(); i-- > 0;) strides[i] = s, s *= shape[i];
  return py::array_t<float>(shape, strides, p->data(), cap);
}

py::array_t<float> float_array(const float* p, const Shape& shape) {
  size_t n = 1;
  for (py::ssize_t d : shape) n *= static_cast<size_t>(d);
  return float_array(std::vector<float>(p, p + n), shape);
}

py::array_t<int> int_array(const std::vector<int>& v) {
  auto* p = new std::vector<int>(v);
  py::capsule cap(p, [](void* q) { delete static_cast<std::vector<int>*>(q); });
  return py::array_t<int>(Shape{static_cast<py::ssize_t>(v.size())},
                          Shape{static_cast<py::ssize_t>(sizeof(int))}, p->data(), cap);
}

py::object param_value(const ParamSpec& s, const void* params, bool shortest) {
  auto real = [shortest](float f) {
    return py::float_(shortest ? std::strtod(fmt::format("{}", f).c_str(), nullptr) : f);
  };
  const auto* bytes = static_cast<const unsigned char*>(params);
  const unsigned char* p = bytes + s.offset;
  switch (s.type) {
    case ParamType::Float: return real(*reinterpret_cast<const float*>(p));
    case ParamType::Int: return py::int_(*reinterpret_cast<const int*>(p));
    case ParamType::Bool: return py::bool_(*reinterpret_cast<const bool*>(p));
    case ParamType::Enum: {
      const int i = *reinterpret_cast<const int*>(p);
      int k = 0;
      std::string cur;
      for (const char* c = s.choices; c; ++c) {
        if (*c == ',' || *c == '\0') {
          if (k++ == i) return py::str(cur);
          cur.clear();
          if (*c == '\0') break;
        } else {
          cur += *c;
        }
      }
      return py::int_(i);
    }
    case ParamType::FloatList: {
      const int n = *reinterpret_cast<const int*>(bytes + s.count_offset);
      const auto* f = reinterpret_cast<const float*>(p);
      py::list l;
      for (int i = 0; i < n; ++i) l.append(real(f[i]));
      return l;
    }
  }
  return py::none();
}

}  // namespace ramppi::python
