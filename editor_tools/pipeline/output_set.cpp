// OutputSet: a command's outputs renamed into place together, with a commit journal that the
// next run in the folder finishes or undoes (output_set.h has the design).
#include "output_set.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "errors.h"
#include "take.h"

namespace fs = std::filesystem;

namespace romface::pipeline {
namespace {

const std::string kJournalPrefix = ".romface-commit.";
const std::string kJournalMagic = "romface-commit 1";

// One path per journal line: '%', '\n' and '\r' percent-escaped (a file name may hold them).
std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '%') out += "%25";
    else if (c == '\n') out += "%0A";
    else if (c == '\r') out += "%0D";
    else out += c;
  }
  return out;
}
bool unescape(const std::string& text, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    const std::string code = text.substr(i + 1, 2);
    if (code == "25") out += '%';
    else if (code == "0A") out += '\n';
    else if (code == "0D") out += '\r';
    else return false;
    i += 2;
  }
  return true;
}

bool all_digits(const std::string& text) {
  if (text.empty() || text.size() > 18) return false;
  for (char c : text)
    if (c < '0' || c > '9') return false;
  return true;
}

// Whether process `pid` no longer runs (an EPERM answer means it runs under another user).
bool process_gone(long pid) {
  return pid > 0 && pid <= INT_MAX && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Whether `name` is a journal's, ".romface-commit.<pid>".
bool is_journal_name(const std::string& name, long& pid) {
  if (name.compare(0, kJournalPrefix.size(), kJournalPrefix) != 0) return false;
  const std::string digits = name.substr(kJournalPrefix.size());
  if (!all_digits(digits)) return false;
  pid = std::stol(digits);
  return true;
}

std::string error_text(int value) { return std::strerror(value ? value : EIO); }

// The folder `path` is in, as the user wrote it (for messages).
std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

// A file's size and inode number (a rename keeps the inode: it tells a renamed temporary).
struct FileId {
  bool exists = false;
  unsigned long long size = 0, inode = 0;
};
FileId file_id(const std::string& path) {
  struct stat info;
  if (::stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) return {};
  return {true, static_cast<unsigned long long>(info.st_size),
          static_cast<unsigned long long>(info.st_ino)};
}

void remove_file(const std::string& path) { (void)std::remove(path.c_str()); }

// Makes renames in `folder` durable (--sync); best effort.
void sync_folder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}

std::string list(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// ---- the journal ------------------------------------------------------------------------------

struct JournalOutput {
  unsigned long long size = 0, inode = 0;
  std::string temp;  // absolute: path + ".tmp.<pid>.<n>"
  std::string path;  // absolute
};
struct Journal {
  long pid = 0;
  std::vector<std::string> journals;  // absolute; the primary first
  std::vector<JournalOutput> outputs;
};

// "romface-commit 1", "pid P", a "journal PATH" line per journal (the primary first), an
// "output SIZE INODE N PATH" line per output: its temporary PATH.tmp.P.N, its size and inode.
std::string journal_text(const Journal& journal) {
  std::string text = kJournalMagic + "\npid " + std::to_string(journal.pid) + "\n";
  for (const std::string& path : journal.journals) text += "journal " + escape(path) + "\n";
  for (const JournalOutput& output : journal.outputs) {
    const std::string n = output.temp.substr(output.temp.find_last_of('.') + 1);
    text += "output " + std::to_string(output.size) + " " + std::to_string(output.inode) + " " + n +
            " " + escape(output.path) + "\n";
  }
  return text;
}

// Parses a journal of process `pid`; false with `why` ("line N: ...") when it is not one.
bool parse_journal(const std::string& text, long pid, Journal& journal, std::string& why) {
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  const auto bad = [&](const std::string& what) {
    why = "line " + std::to_string(number) + ": " + what;
    return false;
  };
  journal.pid = pid;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line != kJournalMagic) return bad("not \"" + kJournalMagic + "\"");
    if (number == 1) continue;
    if (number == 2 && line != "pid " + std::to_string(pid)) return bad("not \"pid <its pid>\"");
    if (number == 2) continue;
    std::istringstream fields(line);
    std::string kind, size, inode, n, rest, path;
    fields >> kind;
    if (kind == "journal") {
      if (!unescape(line.substr(8), path) || path.empty()) return bad("bad journal path");
      journal.journals.push_back(path);
    } else if (kind == "output") {
      fields >> size >> inode >> n;
      std::getline(fields, rest);
      if (!all_digits(size) || !all_digits(inode) || !all_digits(n) || rest.size() < 2 ||
          !unescape(rest.substr(1), path))
        return bad("not \"output SIZE INODE N PATH\"");
      journal.outputs.push_back({std::stoull(size), std::stoull(inode),
                                 path + ".tmp." + std::to_string(pid) + "." + n, path});
    } else {
      return bad("unknown line \"" + kind + "\"");
    }
  }
  if (journal.journals.empty() || journal.outputs.empty()) return bad("no journal or no output");
  return true;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

void remove_journals_of(const Journal& journal) {
  for (std::size_t j = journal.journals.size(); j-- > 0;) remove_file(journal.journals[j]);
}

// Rolls an interrupted commit back (removes its temporaries and journals) or forward (renames
// the temporaries left), as output_set.h's point 4 says, and tells on stderr.
void finish_commit(const std::string& file, const Journal& journal) {
  std::vector<const JournalOutput*> pending;
  std::vector<std::string> done, broken;
  for (const JournalOutput& output : journal.outputs) {
    const FileId temp = file_id(output.temp), final = file_id(output.path);
    if (temp.exists && temp.size == output.size && temp.inode == output.inode)
      pending.push_back(&output);
    else if (!temp.exists && final.size == output.size && final.inode == output.inode)
      done.push_back(output.path);
    else broken.push_back(output.path);
  }
  const std::string intro =
      "warning: " + file + ": romface process " + std::to_string(journal.pid) + " was stopped ";
  if (!broken.empty() && done.empty()) {
    for (const JournalOutput& output : journal.outputs) remove_file(output.temp);
    remove_journals_of(journal);
    std::fprintf(stderr,
                 "%sbefore it replaced its outputs, and the temporary of %s is missing or not the "
                 "file it wrote: undone, the outputs are as they were\n",
                 intro.c_str(), list(broken).c_str());
    return;
  }
  for (const JournalOutput* output : pending)
    if (std::rename(output->temp.c_str(), output->path.c_str()) == 0) done.push_back(output->path);
    else broken.push_back(output->path);
  remove_journals_of(journal);
  std::fprintf(stderr, "%swhile it replaced its outputs: finished %s%s%s\n", intro.c_str(),
               list(done).c_str(),
               broken.empty() ? "" : "; left as they were: ", list(broken).c_str());
}

// Recovers the journal `file` of the dead process `pid` (output_set.h's point 4).
void recover_journal(const std::string& file, long pid) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) return;  // gone meanwhile (another run recovered it)
  Journal journal;
  std::string why;
  if (!parse_journal(text.str(), pid, journal, why)) {
    std::fprintf(stderr, "warning: %s: not a romface commit journal (%s): left alone\n",
                 file.c_str(), why.c_str());
    return;
  }
  bool listed = false;
  for (const std::string& path : journal.journals) listed = listed || same_file(path, file);
  if (!listed) {
    std::fprintf(stderr,
                 "warning: %s: a commit journal of romface process %ld that does not list itself "
                 "(was its folder moved?): left alone\n",
                 file.c_str(), pid);
    return;
  }
  std::error_code ec;
  if (!same_file(journal.journals.front(), file) && !fs::exists(journal.journals.front(), ec)) {
    for (const JournalOutput& output : journal.outputs) remove_file(output.temp);
    remove_journals_of(journal);
    std::fprintf(stderr,
                 "warning: %s: romface process %ld was stopped before it replaced its outputs: "
                 "undone, the outputs are as they were\n",
                 file.c_str(), pid);
    return;
  }
  finish_commit(journal.journals.front(), journal);
}

// The journals of dead processes in `folder` recovered, their stale temporaries removed.
void tidy_folder(const std::string& folder) {
  std::vector<std::pair<std::string, long>> journals;
  std::vector<std::string> stale;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    long pid = 0, writer = 0;
    if (is_journal_name(name, pid)) {
      if (process_gone(pid)) journals.emplace_back(it->path().string(), pid);
    } else if (name.compare(0, kJournalPrefix.size(), kJournalPrefix) == 0) {
      const std::size_t tmp = name.find(".tmp.", kJournalPrefix.size());
      if (tmp != std::string::npos && is_journal_name(name.substr(0, tmp), pid) &&
          tools::is_temp_file_of(name, name.substr(0, tmp), writer) && process_gone(writer))
        stale.push_back(it->path().string());
    }
  }
  for (const auto& [file, pid] : journals) recover_journal(file, pid);
  for (const std::string& file : stale) remove_file(file);
}

// Removes `folder`/`name`.tmp.<pid>.<n> of processes that no longer run.
void remove_stale_temps(const std::string& folder, const std::string& name) {
  std::vector<std::string> stale;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    long pid = 0;
    if (tools::is_temp_file_of(it->path().filename().string(), name, pid) && process_gone(pid))
      stale.push_back(it->path().string());
  }
  for (const std::string& file : stale) remove_file(file);
}

}  // namespace

OutputSet::OutputSet(std::vector<std::string> inputs) : inputs_(std::move(inputs)) {}

OutputSet::~OutputSet() {
  if (committed_) return;
  for (const Output& output : outputs_)
    if (output.written) remove_file(output.temp);
}

OutputSet::Output& OutputSet::declare(const std::string& path) {
  refuse_to_overwrite_inputs(path, inputs_);
  Output output;
  output.path = path;
  output.absolute = fs::absolute(path).lexically_normal().string();
  for (const Output& other : outputs_)
    if (other.absolute == output.absolute || same_file(other.path, path))
      throw UsageError{"output " + path + " is named twice"};
  const std::string folder = fs::path(output.absolute).parent_path().string();
  struct stat info;
  const int why = ::stat(folder.c_str(), &info) != 0           ? errno
                  : !S_ISDIR(info.st_mode)                     ? ENOTDIR
                  : ::access(folder.c_str(), W_OK | X_OK) != 0 ? errno
                                                               : 0;
  if (why != 0)
    throw DataError{path + ": cannot write: " + error_text(why) + " (folder " + folder_of(path) +
                    ")"};
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw DataError{path + ": cannot write: " + error_text(EISDIR)};
  if (tidied_.insert(folder).second) tidy_folder(folder);
  remove_stale_temps(folder, fs::path(output.absolute).filename().string());
  outputs_.push_back(output);
  return outputs_.back();
}

void OutputSet::add(const std::string& path) { declare(path); }

void OutputSet::write(const std::string& path, const ProduceBytes& produce) {
  std::size_t index = outputs_.size();
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].path == path) index = i;
  if (index == outputs_.size()) declare(path);
  Output& output = outputs_[index];
  if (output.written) throw std::logic_error("output " + path + " written twice");
  tools::AtomicWriteOptions options;
  options.sync = sync_outputs();
  const tools::AtomicWriteFailure failure = tools::write_temp_file(path, produce, options);
  if (failure.step == tools::AtomicWriteFailure::Step::produce)
    throw DataError{path + ": " + failure.why};
  if (failure) throw DataError{path + ": cannot write: " + failure.os_error.message()};
  output.temp = failure.temp;
  output.written = true;
  const FileId id = file_id(output.temp);
  output.size = id.size;
  output.inode = id.inode;
}

void OutputSet::write(const std::string& path, const std::string& bytes) {
  write(path, [&bytes](const tools::ByteSink& sink, std::string&) {
    return sink(bytes.data(), bytes.size());
  });
}

void OutputSet::write_journals(const std::vector<std::string>& folders, const std::string& text) {
  tools::AtomicWriteOptions options;
  options.sync = sync_outputs();
  const std::string name = kJournalPrefix + std::to_string(static_cast<long>(getpid()));
  // The primary (the first folder's) last: its rename is the commit point.
  for (std::size_t k = folders.size(); k-- > 0;) {
    const std::string journal = (fs::path(folders[k]) / name).string();
    tools::AtomicWriteFailure failure = tools::write_temp_file(
        journal,
        [&text](const tools::ByteSink& sink, std::string&) {
          return sink(text.data(), text.size());
        },
        options);
    if (!failure && std::rename(failure.temp.c_str(), journal.c_str()) != 0) {
      failure.step = tools::AtomicWriteFailure::Step::rename;
      failure.os_error = std::error_code(errno, std::system_category());
      remove_file(failure.temp);
    }
    if (failure) {
      remove_journals();
      throw DataError{journal + ": cannot write: " + failure.os_error.message()};
    }
    journals_.push_back(journal);
    if (options.sync) sync_folder(folders[k]);
  }
}

void OutputSet::remove_journals() {
  // The primary (written last) removed last.
  for (const std::string& journal : journals_) remove_file(journal);
  journals_.clear();
}

void OutputSet::rename_all(const std::function<void(std::size_t renamed)>& after_rename) {
  std::vector<std::string> renamed, failed;
  std::string reason;
  for (Output& output : outputs_) {
    if (std::rename(output.temp.c_str(), output.path.c_str()) == 0) {
      renamed.push_back(output.path);
      if (after_rename) after_rename(renamed.size());
      continue;
    }
    const std::string why =
        output.path + ": cannot rename " + output.temp + " over it: " + error_text(errno);
    if (renamed.empty()) {
      remove_journals();  // nothing touched: the destructor removes the temporaries
      throw DataError{why};
    }
    remove_file(output.temp);
    if (reason.empty()) reason = why;
    failed.push_back(output.path);
  }
  remove_journals();
  committed_ = true;
  if (!failed.empty())
    throw DataError{reason + "; written: " + list(renamed) +
                    "; left as they were: " + list(failed)};
}

void OutputSet::commit(const std::function<void(std::size_t renamed)>& after_rename) {
  if (committed_) throw std::logic_error("output set committed twice");
  std::vector<std::string> folders;
  Journal journal;
  journal.pid = static_cast<long>(getpid());
  for (const Output& output : outputs_) {
    if (!output.written)
      throw std::logic_error("output " + output.path + " declared but not written");
    const std::string folder = fs::path(output.absolute).parent_path().string();
    bool listed = false;
    for (const std::string& f : folders) listed = listed || f == folder;
    if (!listed) folders.push_back(folder);
    journal.outputs.push_back({output.size, output.inode,
                               output.absolute + output.temp.substr(output.path.size()),
                               output.absolute});
  }
  for (const std::string& folder : folders)
    journal.journals.push_back(
        (fs::path(folder) / (kJournalPrefix + std::to_string(journal.pid))).string());
  // One output needs no journal: its rename is atomic.
  if (outputs_.size() > 1) write_journals(folders, journal_text(journal));
  rename_all(after_rename);
  if (sync_outputs())
    for (const std::string& folder : folders) sync_folder(folder);
}

}  // namespace romface::pipeline
