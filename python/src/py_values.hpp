// Where Python values become C++ values, and C++ arrays numpy arrays: the one route for the
// state of compute(), the mean sequence of restart(), the controls of rollout() and what the
// Python plugins return. The rules (docs/python.md, "Values from Python"):
//
// - An array: whatever exports the buffer protocol (numpy arrays and scalars, memoryviews);
//   anything else goes through numpy.asarray first (lists, tuples, Python numbers).
// - Its element type, size and byte order are read from the buffer's PEP 3118 format and
//   itemsize, never from numpy's C structs (whose layout differs between numpy 1 and 2).
// - Native float32 and float64 are read in place; other real numbers (ints, float16, long
//   double, a byte order not the machine's, e.g. '>f4') are converted by numpy
//   (numpy.asarray(v, dtype=float64): the values, not the bytes). None, str, bytes, complex
//   and object arrays are refused with a TypeError naming what was expected; `floating`
//   refuses integers too (a state).
// - The shape must be one of the accepted ones exactly: a (32, 2) array is not 64 values.
// - Values are stored as float32; `finite` refuses NaN and inf (ValueError).
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "ramppi/sdk/plugin_abi.hpp"

namespace ramppi::python {

using Shape = std::vector<pybind11::ssize_t>;

struct Expect {
  std::string what;           // "compute(x): x", "the cost function's result"
  std::vector<Shape> shapes;  // the accepted shapes (-1: any size on that axis); empty: any
  std::string expected;       // what it should be, for messages: "(64,) costs, one per row of x"
  bool floating = false;      // floating point only (an int array is a TypeError)
  bool finite = false;        // NaN and inf refused (ValueError)
};

// The values of `value` (C order) by the rules above; `shape`, if given, gets its shape.
std::vector<float> float_values(pybind11::handle value, const Expect& e, Shape* shape = nullptr);
// One real number (a 0-d array or one value of shape (1,) too).
double real_number(pybind11::handle value, const std::string& what, const std::string& expected);
// An integer within [lo, hi] (a Python int, or a numpy integer).
long long integer_in(pybind11::handle value, const std::string& what, long long lo, long long hi);

// Fills, at the module's import, the lazily made statics that the calls below reach: numpy
// itself and pybind11's numpy API table (npy_api, filled by importing numpy.core.multiarray on
// first use). Filled later, by the first array a Python plugin's arguments need, two threads
// could race for them: pybind11 before 2.12 fills npy_api under a C++ static guard, and with
// numpy 2 its import (the numpy.core shim) drops the GIL while a second thread, holding the
// GIL, waits on that guard: a deadlock (the pool's workers each calling a Python plugin).
void init_numpy_statics();

// Numpy arrays owning their values, with the strides given (not derived from the dtype).
pybind11::array_t<float> float_array(std::vector<float>&& v, const Shape& shape);
pybind11::array_t<float> float_array(const float* p, const Shape& shape);  // a copy
pybind11::array_t<int> int_array(const std::vector<int>& v);               // a copy

// A plugin parameter's value as a Python value: float, int, bool, str (a choice), and a list
// of floats (a float list, every value). `shortest`: a float as the shortest decimal that
// gives it back (0.8, as a config spells it; Controller.plugins), else its exact float32 value
// (0.800000011920929: what a Python plugin computes with, as the C++ plugin does).
pybind11::object param_value(const ParamSpec& spec, const void* params, bool shortest = false);

}  // namespace ramppi::python
