// A command's outputs change together (editor_tools/pipeline/output_set.h), through the real
// executable: `romface clean -o --take-out` and `romface profile --clean-out` (three outputs in
// two folders) killed with SIGKILL at random moments 30 times each leave, after the next command
// writing in the folder, their outputs all old or all new (byte for byte), never a partial file,
// and after the next run writing those outputs no temporary file at all; under a file size limit
// (ulimit -f: a full disk) they fail with a clear message, keep the old outputs and leave no
// temporary; a journal of an interrupted commit (the documented format, left by a process that
// no longer runs) is finished or undone by the next command in the folder, with a warning.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "folder_names.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using romface_test::BackgroundProcess;
using romface_test::ProcessResult;
using romface_test::dead_pid;
using romface_test::kSampleData;
using romface_test::kSampleProfile;
using romface_test::kSampleJawTrc;

namespace {

const romface_test::TempDir kTemp("cli_atomic_outputs");  // per process: cases run in parallel
const std::string kBrows = kSampleData + "/animface/AnimFace_EyebrowsMoCap.trc";
const std::string kCleaning =
    " --max-gap 10 --order 4 --stable NoseTop,NoseHead,Leye_Inside,Reye_Inside";

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& s) { return romface_test::shell_quote(s); }
std::string text_of(const std::string& path) { return romface_test::read_text_file(path); }

// A fresh, empty folder for one case.
std::string folder(const std::string& name) {
  const std::string path = kTemp.file(name);
  fs::remove_all(path);
  fs::create_directories(path);
  return path;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The names in `dir` that are temporaries or journals of an atomic write.
std::vector<std::string> leftovers(const std::string& dir) {
  return romface_test::names_in(dir, romface_test::is_write_leftover);
}

std::vector<std::string> contents(const std::vector<std::string>& paths) {
  std::vector<std::string> bytes;
  for (const std::string& path : paths) bytes.push_back(text_of(path));
  return bytes;
}

// One command with several outputs, run to completion with the old or the new settings, killed
// during the new ones; `recover` writes something else in one of the folders.
struct Scenario {
  std::string old_run, new_run;
  std::vector<std::string> outputs;
  std::vector<std::string> folders;
  std::vector<std::string> recover;  // one per folder, used in turn
};

ProcessResult run_ok(const std::string& command) {
  const ProcessResult r = romface_test::run_process(command);
  INFO(command << "\n" << r.err);
  REQUIRE(r.exit_code == 0);
  return r;
}

struct KillCounts {
  int killed = 0, finished = 0, left_temps = 0, left_mix = 0;
};

// 30 runs of the new settings killed after a random 0-300 ms (at most 1.25 times a whole run's
// time, so that the kills land in every stage of a fast machine's run too).
KillCounts kill_at_random(const Scenario& s) {
  run_ok(s.new_run);
  const std::vector<std::string> fresh = contents(s.outputs);
  const auto start = std::chrono::steady_clock::now();
  run_ok(s.old_run);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::vector<std::string> old = contents(s.outputs);
  for (std::size_t i = 0; i < old.size(); ++i) REQUIRE(old[i] != fresh[i]);
  std::mt19937 random(20240612u);
  std::uniform_real_distribution<double> delay_ms(0.0, std::min(300.0, 1.25 * run_ms));
  KillCounts counts;
  for (int run = 0; run < 30; ++run) {
    const double delay = delay_ms(random);
    INFO("run " << run << ", killed after " << delay << " ms");
    {
      BackgroundProcess process(s.new_run);
      REQUIRE(process.started());
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay));
      process.send_signal(SIGKILL);
      const ProcessResult r = process.wait(60.0);
      CHECK((r.exit_code == 128 + SIGKILL || r.exit_code == 0));
      (r.exit_code == 0 ? counts.finished : counts.killed) += 1;
    }
    // Right after the kill: every output whole (old or new), a mix only with its journal.
    const std::vector<std::string> now = contents(s.outputs);
    std::size_t news = 0, temps = 0;
    bool journal = false;
    for (std::size_t i = 0; i < now.size(); ++i) {
      CHECK((now[i] == old[i] || now[i] == fresh[i]));
      news += now[i] == fresh[i] ? 1 : 0;
    }
    for (const std::string& dir : s.folders)
      for (const std::string& name : leftovers(dir)) {
        journal = journal || name.rfind(".romface-commit.", 0) == 0;
        temps += 1;
      }
    const bool mix = news != 0 && news != now.size();
    CHECK((!mix || journal));
    counts.left_mix += mix ? 1 : 0;
    counts.left_temps += temps > 0 ? 1 : 0;
    // The next command writing in one of the folders: all old or all new.
    run_ok(s.recover[static_cast<std::size_t>(run) % s.recover.size()]);
    const std::vector<std::string> after = contents(s.outputs);
    CHECK((after == old || after == fresh));
    // The next run writing these outputs: the old ones, and nothing else left.
    run_ok(s.old_run);
    CHECK(contents(s.outputs) == old);
    for (const std::string& dir : s.folders) CHECK(leftovers(dir).empty());
  }
  std::printf("%s\n  killed %d, finished %d, temporaries left by %d kills, a mix by %d\n",
              s.new_run.c_str(), counts.killed, counts.finished, counts.left_temps,
              counts.left_mix);
  return counts;
}

}  // namespace

TEST_CASE("atomic outputs: romface clean -o --take-out killed at random is all old or all new") {
  const std::string dir = folder("kill_clean");
  const std::string clean = cli() + " clean " + q(kSampleJawTrc) + " -o " + q(dir + "/out.trc") +
                            " --take-out " + q(dir + "/out.take") + kCleaning;
  Scenario s;
  s.old_run = clean + " --cutoff 8 --threads 1";
  s.new_run = clean + " --cutoff 12 --threads 1";
  s.outputs = {dir + "/out.trc", dir + "/out.take"};
  s.folders = {dir};
  s.recover = {cli() + " report " + q(kSampleProfile) + " -o " + q(dir + "/report.svg")};
  const KillCounts counts = kill_at_random(s);
  CHECK(counts.killed > 0);
}

TEST_CASE("atomic outputs: romface profile --clean-out killed at random is all old or all new") {
  const std::string dir = folder("kill_profile");
  const std::string cleaned = folder("kill_profile_cleaned");
  const std::string profile = cli() + " profile " + q(kBrows) + " " + q(kSampleJawTrc) + " -o " +
                              q(dir + "/actor.profile.json") + " --clean-out " + q(cleaned) +
                              kCleaning + " -q";
  Scenario s;
  s.old_run = profile + " --cutoff 8 --threads 1";
  s.new_run = profile + " --cutoff 12 --threads 1";
  s.outputs = {dir + "/actor.profile.json", cleaned + "/AnimFace_EyebrowsMoCap.clean.trc",
               cleaned + "/AnimFace_JawMoCap.clean.trc"};
  s.folders = {dir, cleaned};
  s.recover = {cli() + " report " + q(kSampleProfile) + " -o " + q(dir + "/report.svg"),
               cli() + " report " + q(kSampleProfile) + " -o " + q(cleaned + "/report.svg")};
  const KillCounts counts = kill_at_random(s);
  CHECK(counts.killed > 0);
}

namespace {

// The bytes of /bin/sh's `ulimit -f` block: a probe killed at a 1-block limit.
std::size_t ulimit_block() {
  const std::string probe = kTemp.file("ulimit.probe");
  romface_test::run_process("ulimit -f 1; { head -c 4096 /dev/zero > " + q(probe) + "; }");
  const std::size_t block = static_cast<std::size_t>(fs::file_size(probe));
  fs::remove(probe);
  return block;
}

}  // namespace

TEST_CASE("atomic outputs: a full disk (ulimit -f) fails cleanly, keeps the old outputs, leaves nothing") {
  const std::size_t block = ulimit_block();
  REQUIRE((block == 512 || block == 1024));
  SECTION("clean: the first output does not fit") {
    const std::string dir = folder("full_clean");
    const std::string clean = cli() + " clean " + q(kSampleJawTrc) + " -o " + q(dir + "/out.trc") +
                              " --take-out " + q(dir + "/out.take") + kCleaning;
    run_ok(clean + " --cutoff 8");
    const std::vector<std::string> outputs = {dir + "/out.trc", dir + "/out.take"};
    const std::vector<std::string> old = contents(outputs);
    const std::size_t limit = old[0].size() / 2 / block;  // half the TRC
    for (int attempt = 0; attempt < 3; ++attempt) {
      const ProcessResult r = romface_test::run_process("ulimit -f " + std::to_string(limit) +
                                                        "; " + clean + " --cutoff 12");
      CHECK(r.exit_code == 1);
      CHECK(r.err == "romface clean: " + dir + "/out.trc: cannot write: File too large\n");
      CHECK(contents(outputs) == old);
      CHECK(leftovers(dir).empty());
    }
  }
  SECTION("profile: the first cleaned take fits, the second does not") {
    const std::string dir = folder("full_profile");
    const std::string profile = cli() + " profile " + q(kBrows) + " " + q(kSampleJawTrc) + " -o " +
                                q(dir + "/actor.profile.json") + " --clean-out " + q(dir) +
                                kCleaning + " -q";
    run_ok(profile + " --cutoff 8");
    const std::vector<std::string> outputs = {dir + "/AnimFace_EyebrowsMoCap.clean.trc",
                                              dir + "/AnimFace_JawMoCap.clean.trc",
                                              dir + "/actor.profile.json"};
    const std::vector<std::string> old = contents(outputs);
    REQUIRE(old[0].size() + 2 * block < old[1].size());
    const std::size_t limit = (old[0].size() + old[1].size()) / 2 / block;
    for (int attempt = 0; attempt < 3; ++attempt) {
      const ProcessResult r = romface_test::run_process("ulimit -f " + std::to_string(limit) +
                                                        "; " + profile + " --cutoff 12");
      CHECK(r.exit_code == 1);
      CHECK(r.err == "romface profile: " + dir +
                         "/AnimFace_JawMoCap.clean.trc: cannot write: File too large\n");
      CHECK(contents(outputs) == old);
      CHECK(leftovers(dir).empty());
    }
  }
}

namespace {

// A journal as docs/outputs.md documents it, of process `pid`: `journals` (the primary first)
// and per output its path, its temporary's number and the file the temporary was (`written`:
// its size and inode).
struct JournalOutput {
  std::string path;
  int n;
  std::string written;
};
std::string journal_text(long pid, const std::vector<std::string>& journals,
                         const std::vector<JournalOutput>& outputs) {
  std::string text = "romface-commit 1\npid " + std::to_string(pid) + "\n";
  for (const std::string& journal : journals) text += "journal " + journal + "\n";
  for (const JournalOutput& o : outputs) {
    struct stat info {};
    REQUIRE(stat(o.written.c_str(), &info) == 0);
    text += "output " + std::to_string(info.st_size) + " " + std::to_string(info.st_ino) + " " +
            std::to_string(o.n) + " " + o.path + "\n";
  }
  return text;
}
std::string temp_of(const std::string& path, long pid, int n) {
  return path + ".tmp." + std::to_string(pid) + "." + std::to_string(n);
}

// `romface report` writing dir/report.svg: a command writing in the folder.
ProcessResult report_in(const std::string& dir) {
  return romface_test::run_process(cli() + " report " + q(kSampleProfile) + " -o " +
                                   q(dir + "/report.svg"));
}

}  // namespace

TEST_CASE("atomic outputs: a journal left between two renames is finished by the next command") {
  const std::string dir = folder("journal_forward");
  const long pid = dead_pid();
  const std::string a = dir + "/a.trc", b = dir + "/b.take", journal =
                                                                 dir + "/.romface-commit." +
                                                                 std::to_string(pid);
  write_text(a, "new a");  // renamed already
  write_text(b, "old b");
  write_text(temp_of(b, pid, 8), "new bb");
  write_text(journal, journal_text(pid, {journal}, {{a, 7, a}, {b, 8, temp_of(b, pid, 8)}}));
  const ProcessResult r = report_in(dir);
  CHECK(r.exit_code == 0);
  CHECK(r.err == "warning: " + journal + ": romface process " + std::to_string(pid) +
                     " was stopped while it replaced its outputs: finished " + a + ", " + b +
                     "\n");
  CHECK(text_of(a) == "new a");
  CHECK(text_of(b) == "new bb");
  CHECK(leftovers(dir).empty());
}

TEST_CASE("atomic outputs: a journal whose commit cannot be finished is undone by the next command") {
  const std::string dir = folder("journal_back");
  const std::string other = folder("journal_back_primary");
  const long pid = dead_pid();
  const std::string name = "/.romface-commit." + std::to_string(pid);
  const std::string a = dir + "/a.trc", b = dir + "/b.take";
  write_text(a, "old a");
  write_text(b, "old b");
  write_text(temp_of(a, pid, 1), "new a");
  SECTION("a temporary is missing, nothing was renamed") {
    write_text(temp_of(b, pid, 2), "new b");
    const std::string text =
        journal_text(pid, {dir + name}, {{a, 1, temp_of(a, pid, 1)}, {b, 2, temp_of(b, pid, 2)}});
    fs::remove(temp_of(b, pid, 2));
    write_text(dir + name, text);
    const ProcessResult r = report_in(dir);
    CHECK(r.exit_code == 0);
    CHECK(r.err == "warning: " + dir + name + ": romface process " + std::to_string(pid) +
                       " was stopped before it replaced its outputs, and the temporary of " + b +
                       " is missing or not the file it wrote: undone, the outputs are as they "
                       "were\n");
  }
  SECTION("the journal of another folder's commit whose primary journal was never written") {
    write_text(temp_of(b, pid, 2), "new b");
    write_text(dir + name, journal_text(pid, {other + name, dir + name},
                                        {{a, 1, temp_of(a, pid, 1)}, {b, 2, temp_of(b, pid, 2)}}));
    const ProcessResult r = report_in(dir);
    CHECK(r.exit_code == 0);
    CHECK(r.err == "warning: " + dir + name + ": romface process " + std::to_string(pid) +
                       " was stopped before it replaced its outputs: undone, the outputs are as "
                       "they were\n");
  }
  CHECK(text_of(a) == "old a");
  CHECK(text_of(b) == "old b");
  CHECK(leftovers(dir).empty());
}

TEST_CASE("atomic outputs: a journal of a running process or not of romface is left alone") {
  const std::string dir = folder("journal_alone");
  const std::string a = dir + "/a.trc";
  write_text(a, "old a");
  const long live = static_cast<long>(getpid());
  const std::string running = dir + "/.romface-commit." + std::to_string(live);
  write_text(temp_of(a, live, 1), "new a");
  write_text(running, journal_text(live, {running}, {{a, 1, temp_of(a, live, 1)}}));
  const long dead = dead_pid();
  const std::string bad = dir + "/.romface-commit." + std::to_string(dead);
  write_text(bad, "hello\n");
  const ProcessResult r = report_in(dir);
  CHECK(r.exit_code == 0);
  CHECK(r.err == "warning: " + bad +
                     ": not a romface commit journal (line 1: not \"romface-commit 1\"): left "
                     "alone\n");
  CHECK(text_of(a) == "old a");
  CHECK(fs::exists(running));
  CHECK(fs::exists(temp_of(a, live, 1)));
  CHECK(fs::exists(bad));
}
