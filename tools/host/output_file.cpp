#include "host/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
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
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path tmp = dir / fmt::format(".{}.tmp.{}.{}", target.filename().string(),
                                     static_cast<long>(getpid()), g_temp_counter.fetch_add(1));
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
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    write(file);  // a FIFO, a pipe, /dev/stdout, a device: written in place
    return;
  }
  fs::path target = file;
  if (fs::is_symlink(fs::symlink_status(file, ec))) {
    std::error_code link_ec;  // the link's target is replaced, the link kept
    target = fs::weakly_canonical(file, link_ec);
    if (link_ec) {
      throw InputError(
          fmt::format("{}:0: cannot resolve output link: {}", file.string(), link_ec.message()));
    }
  }
  const fs::path tmp = create_temporary_beside(target);
  try {
    write(tmp);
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
    std::FILE* f = std::fopen(p.c_str(), "wb");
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
                           const std::vector<NamedPath>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty()) continue;
    for (const auto& [in_option, in_path] : inputs) {
      if (!in_path.empty() && same_existing_file(path, in_path)) {
        throw InputError(fmt::format("option {}: {} is also the input {} ({}): nothing written",
                                     option, path.string(), in_path.string(), in_option));
      }
    }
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
