// What every subcommand of the beeline CLI shares: the error convention (one
// line on stderr, exit status 2) and writing all outputs or none.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "beeline/io/atomic_file.hpp"

namespace beeline_cli {

constexpr int exit_error = 2;

inline int fail(const std::string& message) {
  std::fprintf(stderr, "beeline: error: %s\n", message.c_str());
  return exit_error;
}

struct Output {
  std::string path;
  std::vector<std::uint8_t> bytes;
};

// Writes every output or none: all are staged as temporary files first, so
// a failure (missing folder, full disk) replaces no existing file. Only a
// rename failing after others succeeded, unlikely within one folder, leaves
// some outputs new; those are then removed.
inline int write_outputs(const std::vector<Output>& outputs) {
  std::vector<std::string> staged;
  std::string error;
  for (const Output& o : outputs) {
    std::string tmp;
    if (!beeline::io::stage_file(o.path, o.bytes.data(), o.bytes.size(), tmp, &error)) {
      for (const std::string& t : staged) std::remove(t.c_str());
      return fail(error);
    }
    staged.push_back(tmp);
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (!beeline::io::commit_file(staged[i], outputs[i].path, &error)) {
      for (std::size_t j = 0; j < i; ++j) std::remove(outputs[j].path.c_str());
      for (std::size_t j = i + 1; j < outputs.size(); ++j) std::remove(staged[j].c_str());
      return fail(error);
    }
  }
  return 0;
}

}  // namespace beeline_cli
