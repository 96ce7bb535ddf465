// OutputSet (editor_tools/pipeline/output_set.h), in-process: outputs appear only at commit()
// and all together; a failed write or an uncommitted set removes every temporary and touches no
// output; declaring an output checks it (exact messages); a process killed between two renames
// (a forked child, SIGKILL from the after-rename hook) leaves a journal the next set in either
// folder finishes; one killed before its journal leaves temporaries the next set removes; and
// stale temporaries are removed by their exact name only.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "errors.h"
#include "folder_names.h"
#include "output_set.h"
#include "run_process.h"
#include "temp_dir.h"

using romface::pipeline::DataError;
using romface::pipeline::OutputSet;
using romface::pipeline::UsageError;
using romface_test::dead_pid;
namespace fs = std::filesystem;

namespace {

const romface_test::TempDir kTemp("output_set");  // per process: cases run in parallel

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
std::string text_of(const std::string& path) { return romface_test::read_text_file(path); }

// The names in `dir` that are not `outputs`: temporaries, journals, anything else.
std::vector<std::string> others(const std::string& dir, const std::vector<std::string>& outputs) {
  return romface_test::names_in(dir, [&](const std::string& name) {
    return std::find(outputs.begin(), outputs.end(), name) == outputs.end();
  });
}

// Runs `body` in a forked child; true when the child died of SIGKILL. `pid`: the child's.
bool killed_in_child(const std::function<void()>& body, long& pid) {
  const pid_t child = fork();
  if (child == 0) {
    try {
      body();
    } catch (...) {
    }
    _exit(3);
  }
  pid = static_cast<long>(child);
  int status = 0;
  waitpid(child, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

void stop_after_first_rename(std::size_t renamed) {
  if (renamed == 1) raise(SIGKILL);
}

}  // namespace

TEST_CASE("OutputSet: outputs appear only at commit, all together, and nothing else is left") {
  const std::string dir = folder("together");
  const std::string a = dir + "/a.trc", b = dir + "/b.take";
  write_text(a, "old a");
  write_text(b, "old b");
  OutputSet set({dir + "/input.trc"});
  set.add(a);
  set.add(b);
  set.write(a, std::string("new a"));
  set.write(b, [](const romface::tools::ByteSink& sink, std::string&) {
    return sink("new ", 4) && sink("b", 1);
  });
  CHECK(text_of(a) == "old a");
  CHECK(text_of(b) == "old b");
  CHECK(others(dir, {"a.trc", "b.take"}).size() == 2);  // the two temporaries
  set.commit();
  CHECK(text_of(a) == "new a");
  CHECK(text_of(b) == "new b");
  CHECK(others(dir, {"a.trc", "b.take"}).empty());
}

TEST_CASE("OutputSet: a failed write or an uncommitted set removes every temporary, no output changes") {
  const std::string dir = folder("failed");
  const std::string a = dir + "/a.trc", b = dir + "/b.c3d";
  write_text(a, "old a");
  write_text(b, "old b");
  SECTION("produce says why") {
    OutputSet set;
    set.write(a, std::string("new a"));
    try {
      set.write(b, [](const romface::tools::ByteSink& sink, std::string& why) {
        sink("half", 4);
        why = "marker \"M\" does not fit";
        return false;
      });
      FAIL("no DataError");
    } catch (const DataError& e) {
      CHECK(e.message == b + ": marker \"M\" does not fit");
    }
  }
  SECTION("produce throws") {
    OutputSet set;
    set.write(a, std::string("new a"));
    CHECK_THROWS_AS(set.write(b,
                              [](const romface::tools::ByteSink& sink, std::string&) -> bool {
                                sink("half", 4);
                                throw std::runtime_error("out of memory");
                              }),
                    std::runtime_error);
  }
  SECTION("never committed") {
    OutputSet set;
    set.write(a, std::string("new a"));
    set.write(b, std::string("new b"));
  }
  CHECK(text_of(a) == "old a");
  CHECK(text_of(b) == "old b");
  CHECK(others(dir, {"a.trc", "b.c3d"}).empty());
}

TEST_CASE("OutputSet: an output is checked when declared: not an input, not twice, a writable folder") {
  const std::string dir = folder("checks");
  const std::string input = dir + "/in.trc";
  write_text(input, "input");
  write_text(dir + "/file", "a file");
  fs::create_directories(dir + "/sub");
  OutputSet set({input});
  try {
    set.add(dir + "/./in.trc");
    FAIL("no UsageError");
  } catch (const UsageError& e) {
    CHECK(e.message == "output " + dir + "/./in.trc is also an input: refusing to overwrite it");
  }
  set.add(dir + "/out.trc");
  try {
    set.add(dir + "/sub/../out.trc");
    FAIL("no UsageError");
  } catch (const UsageError& e) {
    CHECK(e.message == "output " + dir + "/sub/../out.trc is named twice");
  }
  const auto data_error = [&set](const std::string& path) {
    try {
      set.add(path);
    } catch (const DataError& e) {
      return e.message;
    }
    return std::string("no DataError");
  };
  CHECK(data_error(dir + "/none/x.trc") ==
        dir + "/none/x.trc: cannot write: No such file or directory (folder " + dir + "/none)");
  CHECK(data_error(dir + "/file/x.trc") ==
        dir + "/file/x.trc: cannot write: Not a directory (folder " + dir + "/file)");
  CHECK(data_error(dir + "/sub") == dir + "/sub: cannot write: Is a directory");
  // A declared output must be written before commit (a programming error, not the user's).
  CHECK_THROWS_AS(set.commit(), std::logic_error);
  CHECK(others(dir, {"in.trc", "file", "sub"}).empty());
}

TEST_CASE("OutputSet: killed between two renames, the journal is finished by the next set in the folder") {
  const std::string dir = folder("killed_rename");
  const std::string a = dir + "/a.trc", b = dir + "/b.take", other = dir + "/other.svg";
  write_text(a, "old a");
  write_text(b, "old b");
  long child = 0;
  REQUIRE(killed_in_child(
      [&] {
        OutputSet set;
        set.write(a, std::string("new a"));
        set.write(b, std::string("new bb"));
        set.commit(stop_after_first_rename);
      },
      child));
  // The mix a kill between renames leaves, and the journal that records it.
  CHECK(text_of(a) == "new a");
  CHECK(text_of(b) == "old b");
  const std::string journal = dir + "/.romface-commit." + std::to_string(child);
  const std::string pid = std::to_string(child);
  const std::string text = text_of(journal);
  CHECK(text.rfind("romface-commit 1\npid " + pid + "\njournal " + journal + "\noutput 5 ", 0) == 0);
  CHECK(text.find(" " + a + "\noutput 6 ") != std::string::npos);
  CHECK(text.find(" " + b + "\n") != std::string::npos);
  CHECK(others(dir, {"a.trc", "b.take"}).size() == 2);  // the journal, b's temporary
  {
    OutputSet next;  // any command writing in the folder
    next.add(other);
    CHECK(text_of(b) == "new bb");
    next.write(other, std::string("svg"));
    next.commit();
  }
  CHECK(text_of(a) == "new a");
  CHECK(others(dir, {"a.trc", "b.take", "other.svg"}).empty());
}

TEST_CASE("OutputSet: a commit over two folders killed between renames is finished from either") {
  const bool from_second = GENERATE(false, true);
  const std::string one = folder(from_second ? "two_a1" : "two_b1");
  const std::string two = folder(from_second ? "two_a2" : "two_b2");
  const std::string a = one + "/profile.json", b = two + "/take.clean.trc";
  write_text(a, "old a");
  write_text(b, "old b");
  long child = 0;
  REQUIRE(killed_in_child(
      [&] {
        OutputSet set;
        set.write(b, std::string("new b"));  // b's folder holds the primary journal
        set.write(a, std::string("new a"));
        set.commit(stop_after_first_rename);
      },
      child));
  CHECK(text_of(b) == "new b");
  CHECK(text_of(a) == "old a");
  CHECK(others(one, {"profile.json"}).size() == 2);   // a journal, a's temporary
  CHECK(others(two, {"take.clean.trc"}).size() == 1);  // the primary journal
  {
    OutputSet next;
    next.add((from_second ? two : one) + "/other.txt");
  }
  CHECK(text_of(a) == "new a");
  CHECK(text_of(b) == "new b");
  CHECK(others(one, {"profile.json"}).empty());
  CHECK(others(two, {"take.clean.trc"}).empty());
}

TEST_CASE("OutputSet: killed before its journal, the temporaries go with the next set writing them") {
  const std::string dir = folder("killed_write");
  const std::string a = dir + "/a.trc", b = dir + "/b.take";
  write_text(a, "old a");
  write_text(b, "old b");
  long child = 0;
  REQUIRE(killed_in_child(
      [&] {
        OutputSet set;
        set.write(a, std::string("new a"));
        set.write(b, std::string("new b"));
        raise(SIGKILL);
      },
      child));
  CHECK(others(dir, {"a.trc", "b.take"}).size() == 2);
  {
    OutputSet unrelated;  // another output: a's and b's temporaries are not its to remove
    unrelated.add(dir + "/c.trc");
  }
  CHECK(others(dir, {"a.trc", "b.take"}).size() == 2);
  {
    OutputSet next;
    next.add(a);
    next.add(b);
  }
  CHECK(text_of(a) == "old a");
  CHECK(text_of(b) == "old b");
  CHECK(others(dir, {"a.trc", "b.take"}).empty());
}

TEST_CASE("OutputSet: only NAME.tmp.<pid>.<n> of a process that no longer runs is stale") {
  const std::string dir = folder("stale");
  const std::string dead = std::to_string(dead_pid());
  const std::string live = std::to_string(static_cast<long>(getpid()));
  const std::vector<std::string> removed = {"a.trc.tmp." + dead + ".0", "a.trc.tmp." + dead + ".17",
                                            ".romface-commit." + dead + ".tmp." + dead + ".3"};
  const std::vector<std::string> kept = {"a.trc.tmp." + live + ".0",  // a running process
                                         "a.trc.tmp." + dead,         // not the pattern
                                         "a.trc.tmp.x.0",
                                         "a.trc.tmp." + dead + ".0.bak",
                                         "a.trc.tmp." + dead + ".",
                                         "a.trc.tmpfile",
                                         "xa.trc.tmp." + dead + ".0",
                                         "b.trc.tmp." + dead + ".0",  // not an output of this set
                                         ".romface-commit." + dead + ".tmp." + live + ".3",
                                         ".romface-commit.x.tmp." + dead + ".3"};
  for (const std::string& name : removed) write_text(dir + "/" + name, "stale");
  for (const std::string& name : kept) write_text(dir + "/" + name, "keep");
  {
    OutputSet set;
    set.add(dir + "/a.trc");
  }
  for (const std::string& name : removed) CHECK_FALSE(fs::exists(dir + "/" + name));
  for (const std::string& name : kept) CHECK(fs::exists(dir + "/" + name));
}
