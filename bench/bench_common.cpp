#include "bench_common.h"

#include <sys/resource.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "mm/analysis/metrics.h"

namespace mm::bench {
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
  if (!output.empty() && output.size() < 100000) message += "\n--- its output ---\n" + output;
  throw std::runtime_error(message);
}

double clock_ms(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace

std::string quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

double run(const std::string& command) {
  const auto t0 = Clock::now();
  const int status = std::system(("( " + command + " ) 1>&2").c_str());
  const double seconds = ms_since(t0) / 1000;
  check_status(status, command, "");
  return seconds;
}

std::string capture(const std::string& command) {
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) check_status(-1, command, "");
  std::string output;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  check_status(::pclose(pipe), command, output);
  return output;
}

std::string executable_dir() {
  return std::filesystem::canonical("/proc/self/exe").parent_path().string();
}

bool parse_size(const std::string& text, int& w, int& h) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) == 2 && w >= 16 && h >= 16 && w <= 8192 &&
         h <= 8192;
}

void write_raw(const std::string& file, const std::vector<const RgbImage*>& frames, bool append) {
  std::ofstream out(file, std::ios::binary | (append ? std::ios::app : std::ios::trunc));
  for (const RgbImage* img : frames)
    out.write(reinterpret_cast<const char*>(img->pixels.data()), std::streamsize(img->pixels.size()));
  if (!out) throw std::runtime_error("cannot write " + file);
}

std::vector<RgbImage> split_raw(const std::string& bytes, int width, int height) {
  std::vector<RgbImage> frames;
  const std::size_t frame_bytes = std::size_t(width) * std::size_t(height) * 3;
  for (std::size_t at = 0; at + frame_bytes <= bytes.size(); at += frame_bytes) {
    frames.emplace_back(width, height);
    std::copy_n(bytes.begin() + std::ptrdiff_t(at), frame_bytes, frames.back().pixels.begin());
  }
  return frames;
}

std::vector<RgbImage> read_raw(const std::string& file, int width, int height, std::size_t count) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t expected = std::size_t(width) * std::size_t(height) * 3 * count;
  if (bytes.size() != expected)
    throw std::runtime_error(file + ": " + std::to_string(bytes.size()) + " bytes, expected " +
                             std::to_string(count) + " rgb24 frames of " + std::to_string(width) + "x" +
                             std::to_string(height) + " (" + std::to_string(expected) + " bytes)");
  return split_raw(bytes, width, height);
}

double sequence_psnr(const std::vector<RgbImage>& test, const std::vector<RgbImage>& reference) {
  if (test.size() != reference.size())
    throw std::invalid_argument("sequence_psnr: " + std::to_string(test.size()) + " frames against " +
                                std::to_string(reference.size()));
  analysis::PsnrAccumulator sum;
  for (std::size_t i = 0; i < test.size(); ++i) sum.add(analysis::psnr(test[i], reference[i]));
  return sum.total().rgb;
}

std::string fixed(double v, int decimals, const char* na) {
  if (std::isnan(v)) return na;
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string general(double v, const char* na) {
  if (std::isnan(v)) return na;
  char text[64];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

void write_csv(const std::string& file, const std::vector<std::vector<std::string>>& rows) {
  std::ofstream out(file);
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::string f = row[i];
      if (f.find_first_of(",\"") != std::string::npos) {
        std::string q = "\"";
        for (const char c : f) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        f = q + "\"";
      }
      out << f << (i + 1 < row.size() ? "," : "\n");
    }
  if (!out) throw std::runtime_error("cannot write " + file);
}

void plot(const std::string& csv, const std::string& png) {
  // Appended piece by piece: `" " + quote(...)` (operator+(const char*, string&&))
  // trips GCC 12's -Wrestrict false positive at -O3.
  std::string args;
  for (const std::string& word : {quote(MM_BENCH_PLOT_PY), quote(csv), std::string("-o"), quote(png)})
    args.append(" ").append(word);
  // Debian's python3-matplotlib is for /usr/bin/python3, which a python3
  // earlier on PATH (a virtualenv, pyenv) may not see.
  for (const char* python : {"python3", "/usr/bin/python3"})
    if (std::system((std::string(python) + " -c 'import matplotlib' > /dev/null 2>&1").c_str()) == 0) {
      run(python + args);
      std::printf("wrote %s\n", png.c_str());
      return;
    }
  std::printf("no python3 with matplotlib (Debian: python3-matplotlib) to draw the chart; later: python3%s\n",
              args.c_str());
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double process_cpu_ms() {
  return clock_ms(CLOCK_PROCESS_CPUTIME_ID);
}

double thread_cpu_ms() {
  return clock_ms(CLOCK_THREAD_CPUTIME_ID);
}

double children_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) * 1e-3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

}  // namespace mm::bench
