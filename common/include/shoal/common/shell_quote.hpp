#pragma once
// One word for a POSIX shell, whatever it holds: 'word', each ' in it written '\''. For command
// lines a shell splits again (a Slurm batch script, ssh's remote command).
#include <string>

namespace shoal {

inline std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace shoal
