#pragma once
// A count with its noun in the right number, for messages and logs.

#include <string>

namespace polydem {

/// "1 thread", "2 threads", "0 threads": the noun's plural is regular (noun + "s").
inline std::string counted(long long count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

}  // namespace polydem
