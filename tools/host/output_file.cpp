#include "host/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "host/errors.hpp"

namespace sideslip::host {
namespace fs = std::filesystem;

namespace {

std::atomic<unsigned> g_temp_counter{0};

// A new, empty file beside target, created with O_EXCL (mode 0666 less the umask, as an
// ofstream would create it).
fs::path create_temporary_beside(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // A name of up to 255 bytes is a valid output; with ".tmp.PID.N" around it the temporary's
  // would not be (ENAMETOOLONG), so a long name is shortened in the temporary only.
  constexpr std::size_t kMaxNameBytesKept = 200;
  const std::string name = target.filename().string().substr(0, kMaxNameBytesKept);
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path tmp = dir / fmt::format(".{}.tmp.{}.{}", name, static_cast<long>(getpid()),
                                     g_temp_counter.fetch_add(1));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return tmp;
    }
    if (errno != EEXIST) {
      throw InputError(fmt::format("{}:0: cannot create output file: {}", target.string(),
                                   std::strerror(errno)));
    }
  }
  throw InputError(fmt::format("{}:0: cannot create a temporary beside it", target.string()));
}

// /dev/... and /proc/...: devices and the process's own descriptors, never replaced.
bool is_system_path(const fs::path& p) {
  std::error_code ec;
  const std::string a = fs::absolute(p, ec).lexically_normal().string();
  return a.rfind("/dev/", 0) == 0 || a.rfind("/proc/", 0) == 0;
}

// An error message about the temporary, told about the user's file instead.
std::string renamed(std::string what, const fs::path& tmp, const fs::path& file) {
  const std::string from = tmp.string();
  for (std::size_t at = what.find(from); at != std::string::npos;
       at = what.find(from, at + file.string().size())) {
    what.replace(at, from.size(), file.string());
  }
  return what;
}

bool same_existing_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

// Absolute and normalised, following the links that exist, for paths not yet written.
fs::path comparable(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? p.lexically_normal() : c;
}

}  // namespace

void write_file_atomically(const fs::path& file,
                           const std::function<void(const fs::path&)>& write) {
  std::error_code ec;  // a missing file is no error here: status() then says "not found"
  const fs::file_status st = fs::status(file, ec);  // through links, to what is written
  if (fs::is_directory(st)) {
    throw InputError(fmt::format("{}:0: output is a directory", file.string()));
  }
  // A FIFO, a pipe, a device, and anything under /dev or /proc (/dev/stdout redirected to a
  // file resolves to that file: renaming onto it would replace the shell's file): in place.
  if ((fs::exists(st) && !fs::is_regular_file(st)) || is_system_path(file)) {
    write(file);
    return;
  }
  // A symlink (a chain, a dangling one included) keeps being a link: its target is written.
  fs::path target = file;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    std::error_code link_ec;
    const fs::path next = fs::read_symlink(target, link_ec);
    if (link_ec || hops == 40) {
      throw InputError(fmt::format("{}:0: cannot resolve output link: {}", file.string(),
                                   link_ec ? link_ec.message() : "too many levels"));
    }
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  if (is_system_path(target)) {
    write(target);
    return;
  }
  const fs::path tmp = create_temporary_beside(target);
  // An existing file keeps its permissions (a 0600 file stays 0600).
  const fs::file_status old = fs::status(target, ec);
  if (fs::is_regular_file(old)) fs::permissions(tmp, old.permissions(), ec);
  try {
    write(tmp);
  } catch (const InputError& e) {
    fs::remove(tmp, ec);
    throw InputError(renamed(e.what(), tmp, file));  // name the user's file, not the temporary
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    throw std::runtime_error(renamed(e.what(), tmp, file));
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw InputError(
        fmt::format("{}:0: cannot rename output into place: {}", file.string(), ec.message()));
  }
}

void write_text_file(const fs::path& file, const std::string& text) {
  write_file_atomically(file, [&](const fs::path& p) {
    // Written in place (a device, /dev/stdout): appended, so "--output /dev/stdout >> log"
    // keeps what the log held; a temporary is new either way.
    std::FILE* f = std::fopen(p.c_str(), p == file || is_system_path(p) ? "ab" : "wb");
    if (f == nullptr) {
      throw InputError(
          fmt::format("{}:0: cannot create output file: {}", file.string(), std::strerror(errno)));
    }
    const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) throw InputError(fmt::format("{}:0: write error", file.string()));
  });
}

void refuse_output_clashes(const std::vector<NamedPath>& outputs,
                           const std::vector<NamedPath>& inputs, bool folders_exist) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty()) continue;
    // Where the file cannot be written at all: said now, not after the whole run (a calibrate
    // into a missing folder fitted, then failed to rename).
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      throw InputError(fmt::format("option {}: {} is a folder, not a file: nothing written", option,
                                   path.string()));
    }
    const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (folders_exist && !fs::is_directory(folder, ec)) {
      throw InputError(fmt::format("option {}: the folder {} does not exist: nothing written",
                                   option, folder.string()));
    }
    for (const auto& [in_option, in_path] : inputs) {
      if (!in_path.empty() && same_existing_file(path, in_path)) {
        throw InputError(fmt::format("option {}: {} is also the input {} ({}): nothing written",
                                     option, path.string(), in_path.string(), in_option));
      }
    }
    if (is_system_path(path)) continue;  // /dev/null twice is no clash
    for (std::size_t j = 0; j < i; ++j) {
      if (!outputs[j].second.empty() && comparable(outputs[j].second) == comparable(path)) {
        throw InputError(fmt::format("options {} and {} name the same file {}: nothing written",
                                     outputs[j].first, option, path.string()));
      }
    }
  }
}

std::vector<NamedPath> dataset_inputs(const std::string& option, const fs::path& dir) {
  std::vector<NamedPath> in;
  for (const char* name : {"t.txt", "vx.txt", "yawRate.txt", "ayCG.txt", "delta.txt",
                           "beta_true.txt", "axCG.txt", "vy.txt", "truth.csv"}) {
    in.emplace_back(option, dir / name);
  }
  return in;
}

}  // namespace sideslip::host
