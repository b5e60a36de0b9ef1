// What a run does to its output folder, by kind — a whole run, a shard, or an MPI rank other than
// rank 0 — behind one interface, the way COLMAP gives each reconstruction mode its controller:
//
//   whole run  the folder's exclusive lock; the previous run's files removed (or, --resume, the
//              intact ones kept); manifest.journal while it runs; manifest.json (from the
//              journal) and stats.json at the end. Rank 0 of an MPI run is one, handing out rows
//              to the other ranks and journaling what they report (jobs/cluster.h).
//   shard      a shared lock on the folder and its own on shards/NAME.lock; only its rectangle's
//              files removed or kept; shards/NAME.job.toml, NAME.journal, NAME.stats.json
//              (jobs/shards.h); `hogel merge` writes the manifest.
//   MPI rank   no lock and nothing removed (rank 0 prepared the folder); writes only the hogel
//              files of the rows it is handed and reports them, and its stats, to rank 0.
//
// RunJob (jobs/runner.h) opens the session once everything has been checked, renders the
// batches it hands out, and finishes it; nothing else in the run depends on its kind.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/stats_file.h"
#include "jobs/job.h"

namespace hogel {

class Cluster;
class FolderTableCache;
class Progress;

// What every kind of session is opened with.
struct SessionSetup {
  const Job* job = nullptr;                     // the job as written (its resolved TOML is kept)
  const ManifestHeader* header = nullptr;       // what the manifest will say; its job hash
  HogelRect rect;                               // the hogels of this run (a shard's rectangle)
  bool shard = false;                           // --hogels / --shard: a shard of the folder
  bool resume = false;                          // keep what is complete and is this job's
  Cluster* cluster = nullptr;                   // an MPI run's processes; null for one process
  FolderTableCache* cache = nullptr;            // tables to keep in the folder's cache/
  std::function<void(const std::string&)> log;  // a line of the stage log
};

// Hogels to render next, and the rectangle they lie in (orthogonal planes tile it).
struct Batch {
  std::vector<HogelIndex> hogels;
  HogelRect area;
};

class RunSession {
 public:
  virtual ~RunSession() = default;
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  // Opens the folder as the setup's kind of run does; throws InputError / RuntimeError, having
  // removed nothing when the folder cannot be this run's.
  static std::unique_ptr<RunSession> Open(const SessionSetup& setup, Progress* progress);

  const OutputDir& Dir() const { return dir_; }
  // Where the files finished by this process are recorded. Thread-safe.
  virtual EntryLog* Log() = 0;
  // Whether this process writes the files all processes of the run share (the light field's
  // direction table): all but an MPI rank other than 0.
  virtual bool WritesSharedFiles() const { return true; }
  // The hogels left for this session to render (this process and, for rank 0, the others), and
  // those kept from an earlier run.
  int64_t Left() const { return int64_t(todo_.size()); }
  int64_t Resumed() const { return resumed_; }
  // The next batch this process renders, or nullopt when there is none; `finished` is how many
  // hogels of the previous batch it finished (MPI ranks report them).
  virtual std::optional<Batch> Next(int64_t finished) = 0;
  // After every batch rendered without interruption: writes what this kind writes at the end and
  // returns the stats the run reports (an MPI run's rank 0: all ranks'). Throws RuntimeError when
  // the run cannot be finished (an MPI rank stopped early).
  virtual RunStats Finish(const RunStats& mine) = 0;

 protected:
  explicit RunSession(OutputDir dir) : dir_(std::move(dir)) {}
  OutputDir dir_;
  std::vector<HogelIndex> todo_;
  int64_t resumed_ = 0;
};

}  // namespace hogel
