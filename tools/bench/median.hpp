// The benchmarks' statistic: the median of a sample (the mean of the middle two when even).
#pragma once

#include <algorithm>
#include <vector>

namespace dmoc::bench {

inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace dmoc::bench
