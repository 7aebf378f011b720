#pragma once
// Test helper: a whole 1D dataset of doubles from an open HDF5 file.
#include <H5Cpp.h>
#include <string>
#include <vector>

namespace fsi::test {
inline std::vector<double> read_1d(H5::H5File& f, const std::string& path) {
  H5::DataSet ds = f.openDataSet(path);
  hsize_t n = 0;
  ds.getSpace().getSimpleExtentDims(&n);
  std::vector<double> v(n);
  ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}
}  // namespace fsi::test
