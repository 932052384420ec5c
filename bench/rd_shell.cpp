#include "rd_shell.h"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace rd {
namespace {

void check_status(int status, const std::string& command, const std::string& output) {
  std::string why;
  if (status == -1)
    why = "could not be started";
  else if (WIFSIGNALED(status))
    why = "killed by signal " + std::to_string(WTERMSIG(status));
  else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    why = "exited with status " + std::to_string(WEXITSTATUS(status));
  if (why.empty()) return;
  std::string message = "command " + why + ": " + command;
  if (!output.empty()) message += "\n--- its output ---\n" + output;
  throw std::runtime_error(message);
}

}  // namespace

std::string quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

double run(const std::string& command) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(("( " + command + " ) 1>&2").c_str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  check_status(status, command, "");
  return seconds;
}

std::string run_capture(const std::string& command) {
  std::FILE* pipe = ::popen(("( " + command + " ) 2>&1").c_str(), "r");
  if (!pipe) check_status(-1, command, "");
  std::string output;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  check_status(::pclose(pipe), command, output);
  return output;
}

std::filesystem::path executable_dir() {
  return std::filesystem::canonical("/proc/self/exe").parent_path();
}

}  // namespace rd
