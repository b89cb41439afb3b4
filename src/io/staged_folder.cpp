#include "io/staged_folder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

namespace flockbox {
namespace fs = std::filesystem;
namespace {

constexpr const char* kTmp = ".tmp-";
constexpr const char* kOld = ".old-";

// ".<name>" (built by appending: gcc 12 warns falsely about "." + std::string).
std::string hidden(const fs::path& final_dir) {
  std::string n(1, '.');
  n += final_dir.filename().string();
  return n;
}

fs::path make_sibling(const fs::path& final_dir, const char* tag) {
  std::string name = hidden(final_dir);
  name += tag;
  name += std::to_string(::getpid());
  name += "-XXXXXX";
  std::string templ = (final_dir.parent_path() / name).string();
  if (::mkdtemp(templ.data()) == nullptr)
    throw std::runtime_error("cannot create a folder next to '" + final_dir.string() + "': " + std::strerror(errno));
  // mkdtemp makes it 0700; a run folder gets the usual permissions.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::chmod(templ.c_str(), 0777 & ~mask);
  return templ;
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

struct Sibling {
  fs::path path;
  bool tmp = false;
  pid_t pid = 0;
  fs::file_time_type mtime;
};

// ".<name>.tmp-<pid>-XXXXXX" / ".<name>.old-<pid>-XXXXXX" next to final_dir.
std::vector<Sibling> siblings(const fs::path& final_dir) {
  std::vector<Sibling> out;
  std::error_code ec;
  const std::string prefix = hidden(final_dir);
  for (const auto& e : fs::directory_iterator(final_dir.parent_path(), ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string rest = n.substr(prefix.size());
    const bool tmp = rest.rfind(kTmp, 0) == 0, old = rest.rfind(kOld, 0) == 0;
    if (!tmp && !old) continue;
    const std::string tail = rest.substr(5);  // "<pid>-XXXXXX"
    const auto dash = tail.find('-');
    if (dash == std::string::npos || dash == 0 || tail.size() != dash + 7) continue;
    if (tail.find_first_not_of("0123456789") != dash) continue;
    std::error_code ec2;
    if (!e.is_directory(ec2)) continue;
    Sibling s;
    s.path = e.path();
    s.tmp = tmp;
    s.pid = static_cast<pid_t>(std::stol(tail.substr(0, dash)));
    s.mtime = fs::last_write_time(e.path(), ec2);
    out.push_back(s);
  }
  return out;
}

bool alive(pid_t pid) {
  if (pid == ::getpid()) return true;  // ours: owned by a live StagedFolder
  return ::kill(pid, 0) == 0 || errno == EPERM;
}

}  // namespace

fs::path normalized_folder(const fs::path& p) {
  fs::path a = fs::absolute(p).lexically_normal();
  if (a.filename().empty() && a.has_parent_path() && a != a.root_path()) a = a.parent_path();
  return a;
}

std::string recover_staged_folder(const fs::path& final_in, const std::function<bool(const fs::path&)>& is_complete) {
  const fs::path final_dir = normalized_folder(final_in);
  std::vector<Sibling> stale;
  for (const auto& s : siblings(final_dir))
    if (!alive(s.pid)) stale.push_back(s);
  if (stale.empty()) return "";
  std::string what;
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) {
    // Crashed between the renames: prefer the newest complete new folder, else the previous one.
    const Sibling* pick = nullptr;
    for (const auto& s : stale)
      if (s.tmp && is_complete(s.path) && (!pick || s.mtime > pick->mtime)) pick = &s;
    if (!pick)
      for (const auto& s : stale)
        if (!s.tmp && (!pick || s.mtime > pick->mtime)) pick = &s;
    if (pick && std::rename(pick->path.c_str(), final_dir.c_str()) == 0) {
      what = "recovered " + final_dir.string() + " from " + pick->path.filename().string() +
             (pick->tmp ? " (a finished run interrupted while being swapped in)" : " (the previous run)");
      fsync_dir(final_dir.parent_path());
    }
  }
  long removed = 0;
  for (const auto& s : stale)
    if (fs::exists(s.path, ec)) removed += fs::remove_all(s.path, ec) > 0;
  if (removed > 0)
    what += (what.empty() ? "" : "; ") + std::string("removed ") + std::to_string(removed) +
            " leftover temporary folder(s) of a killed run next to " + final_dir.string();
  return what;
}

StagedFolder::StagedFolder(const fs::path& final_dir) : final_(normalized_folder(final_dir)) {
  std::error_code ec;
  fs::create_directories(final_.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create folder '" + final_.parent_path().string() + "': " + ec.message());
  staging_ = make_sibling(final_, kTmp);
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::commit() {
  if (committed_) return;
  std::error_code ec;
  const fs::path parent = final_.parent_path();
  fsync_dir(staging_);
  if (!fs::exists(final_, ec)) {
    if (std::rename(staging_.c_str(), final_.c_str()) != 0)
      throw std::runtime_error("cannot move '" + staging_.string() + "' to '" + final_.string() +
                               "': " + std::strerror(errno));
    committed_ = true;
    fsync_dir(parent);
    return;
  }
  const fs::path old = make_sibling(final_, kOld);  // empty: rename() may replace an empty folder
  if (std::rename(final_.c_str(), old.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    fs::remove(old, ec);
    throw std::runtime_error("cannot move the previous '" + final_.string() + "' aside: " + why);
  }
  if (std::rename(staging_.c_str(), final_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::rename(old.c_str(), final_.c_str());  // put the previous folder back
    throw std::runtime_error("cannot move '" + staging_.string() + "' to '" + final_.string() + "': " + why);
  }
  committed_ = true;
  fsync_dir(parent);
  fs::remove_all(old, ec);  // a failure here leaves a .old sibling; the next recovery removes it
}

}  // namespace flockbox
