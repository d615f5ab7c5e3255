#pragma once
// Running one of shoal's Python scripts (the report, the tuner's plots) with Debian's python3,
// whatever Python the caller lives in.
//
// Python finds its prefix, hence sys.path, from argv[0]: a bare "python3" is looked up in PATH,
// so a `shoal run` started from a pyenv or a venv gave the report that Python's library, and no
// yaml. So argv[0] is the interpreter's full path, `-I` makes it ignore every PYTHON* variable
// and the user's site-packages, and PYTHONHOME, PYTHONPATH and VIRTUAL_ENV are dropped from its
// environment as well (for whatever the script starts in turn).
#include <filesystem>
#include <string>
#include <vector>

namespace shoal {

// The interpreter every script runs under: Debian's, with python3-yaml, numpy and matplotlib.
inline constexpr const char* kPythonInterpreter = "/usr/bin/python3";

// Runs `kPythonInterpreter -I script args...` and waits for it. The script dies with the
// caller (PR_SET_PDEATHSIG), so a killed campaign leaves no report or plot behind. Returns its
// exit code; 127 when it could not be started; 128 + N when signal N ended it.
// @throws std::runtime_error when fork fails
int run_python_script(const std::filesystem::path& script, const std::vector<std::string>& args);

}  // namespace shoal
