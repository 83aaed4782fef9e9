// The columns of a hapticgen --truth CSV (a header row of names, then one row
// of numbers per frame), shared by the tests and the benchmarks that compare
// a pipeline's output with the generated scene's truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace haptic_test {

// One vector per row, the values of `names` in that order (NaN where a row
// is short). Names the header lacks are listed in *missing (when given) and
// read as column 0.
inline std::vector<std::vector<double>> read_truth_columns(const std::string &path,
                                                           const std::vector<std::string> &names,
                                                           std::vector<std::string> *missing) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  std::vector<size_t> idx;
  for (const std::string &n : names) {
    const auto it = std::find(header.begin(), header.end(), n);
    if (it == header.end() && missing) missing->push_back(n);
    idx.push_back(it == header.end() ? 0 : static_cast<size_t>(it - header.begin()));
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(std::atof(c.c_str()));
    std::vector<double> r;
    for (size_t i : idx) r.push_back(i < v.size() ? v[i] : NAN);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace haptic_test
