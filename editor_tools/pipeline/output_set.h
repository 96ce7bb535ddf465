// A command's outputs, changed together: OutputSet. Every `romface` command that writes files
// declares them first, writes each to a temporary beside it, and renames them all into place at
// the end, so a failure or a kill leaves its outputs all old or all new, never a mix, and leaves
// no temporary file that a later run does not remove.
//
// The design (docs/outputs.md for users, with the journal's format):
// 1. add(PATH), before any work: PATH may not be an input (UsageError) or named twice; its
//    folder must exist and be writable and PATH may not be a folder (DataError "PATH: cannot
//    write: REASON (folder F)"). The first add() in a folder tidies it (4 and 5 below).
// 2. write(PATH, ...): the bytes go to PATH.tmp.<pid>.<n> (io/take.h's write_temp_file), whole
//    and closed (fsync'ed with --sync). A failure throws DataError; the set's destructor then
//    removes every temporary it wrote: no output is touched.
// 3. commit(): with two or more outputs, a journal FOLDER/.romface-commit.<pid> first, in every
//    folder the outputs are in, each written whole to a temporary and renamed (so a journal only
//    ever exists complete), listing the journals and, per output, its temporary's number, size
//    and inode and its absolute path. The other folders' journals are written first and the journal
//    of the first output's folder (the primary) last: its rename is the commit point. Then every
//    temporary is renamed over its output, then the journals are removed, the primary last.
//    With --sync the folders are fsync'ed after the journals and after the renames.
// 4. Recovery, when a run tidies a folder: a journal whose process no longer runs (kill(pid, 0)
//    fails with ESRCH) is of a commit that was interrupted. A primary journal whose outputs are
//    each either still their temporary (the recorded size and inode) or already renamed (the
//    output is that inode: a rename keeps it) is finished: the rest is renamed (roll forward).
//    If one is neither (someone removed or changed it) and nothing was renamed yet, the
//    temporaries are removed (roll back); if some were renamed, the rest is finished. A
//    journal of another folder whose primary is gone is of a commit that never reached its
//    commit point: its temporaries are removed (roll back). Each prints a warning naming the
//    journal and what it did.
// 5. Stale temporaries: add(PATH) removes the files named exactly PATH.tmp.<pid>.<n> whose
//    process no longer runs (a kill during a write leaves a full-size one), and the journals'
//    own temporaries .romface-commit.<pid>.tmp.<pid>.<n>; never any other file.
// A process id reused by a live process keeps its leftovers until that process ends. Only a
// folder a command writes in is tidied (reading commands never change files).
#pragma once

#include <cstddef>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "cli_io.h"

namespace romface::pipeline {

class OutputSet {
 public:
  // `inputs`: the files no output may be (an input is never overwritten).
  explicit OutputSet(std::vector<std::string> inputs = {});
  // Not committed: every temporary written is removed and no output touched.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Declares an output (1 above); a second add() of the same path is a UsageError.
  void add(const std::string& path);
  // Writes a declared output's bytes to its temporary (2 above); `produce` streams them into
  // the sink. Errors throw DataError "PATH: cannot write: REASON" (the OS's), "PATH: WHY" when
  // produce returns false with `why`. An output not declared yet is declared first.
  void write(const std::string& path, const ProduceBytes& produce);
  void write(const std::string& path, const std::string& bytes);
  // Renames every output into place (3 above); every declared output must have been written.
  // A rename that fails before any other throws DataError and touches nothing; one that fails
  // after others (it should not: the folders were checked) still renames the rest and throws
  // DataError naming what was and was not written. `after_rename(n)`, when given, runs after
  // the n-th rename (tests stop the process there).
  void commit(const std::function<void(std::size_t renamed)>& after_rename = {});

 private:
  struct Output {
    std::string path;                        // as given
    std::string absolute;                    // absolute, normalised
    std::string temp;                        // its temporary once written
    unsigned long long size = 0, inode = 0;  // the temporary's
    bool written = false;
  };
  Output& declare(const std::string& path);
  void write_journals(const std::vector<std::string>& folders, const std::string& text);
  void remove_journals();
  void rename_all(const std::function<void(std::size_t renamed)>& after_rename);

  std::vector<std::string> inputs_;
  std::vector<Output> outputs_;
  std::set<std::string> tidied_;       // folders tidied by this set
  std::vector<std::string> journals_;  // journals written (removed again on failure)
  bool committed_ = false;
};

}  // namespace romface::pipeline
