// The kinds of run session (jobs/run_session.h): a whole run, a shard, an MPI rank other than 0.
#include <set>

#include "common/error.h"
#include "common/progress.h"
#include "jobs/cluster.h"
#include "jobs/output_folder.h"
#include "jobs/run_session.h"
#include "jobs/shards.h"
#include "jobs/table_cache.h"

namespace hogel {
namespace {

// The hogels of `rect` that no kept file holds, row by row.
std::vector<HogelIndex> Todo(const HogelRect& rect, const std::vector<ManifestEntry>& kept) {
  std::set<std::pair<int, int>> done;
  for (const ManifestEntry& e : kept) {
    if (e.kind != FileKind::kHogelImage) continue;
    for (int c = e.col0; c < e.col1; ++c) done.insert({c, e.row});
  }
  std::vector<HogelIndex> todo;
  for (const HogelIndex& h : rect.Hogels()) {
    if (!done.count({h.col, h.row})) todo.push_back(h);
  }
  return todo;
}

// The tables built for this run, kept in the folder's cache/ (one writer at a time).
void StoreCache(const OutputDir& dir, FolderTableCache* cache) {
  if (!cache) return;
  BriefWriteLock shared_files(dir);
  cache->Store(dir);
}

// A fresh run must be able to write its first hogel's files before it removes anything.
void CheckFirstFiles(const OutputDir& dir, const ManifestHeader& header, const HogelRect& rect) {
  const FileNaming naming = header.Naming();
  CheckCanWrite(dir, naming.Colour({rect.col0, rect.row0}));
  if (header.depth) CheckCanWrite(dir, naming.Depth({rect.col0, rect.row0}));
}

class WholeRun : public RunSession {
 public:
  WholeRun(const SessionSetup& s, Progress* progress)
      : RunSession(OutputDir::Open(s.job->output.dir, /*create=*/true)),
        setup_(s),
        progress_(progress),
        lock_(dir_, kLockName, LockMode::kExclusive) {
    CheckReservedNames(dir_);
    StoreCache(dir_, s.cache);
    std::vector<ManifestEntry> kept;
    if (s.resume) {
      kept = ResumableEntries(dir_, *s.header, s.rect);
    } else {
      CheckFirstFiles(dir_, *s.header, s.rect);
      RemovePreviousRun(dir_);
    }
    dir_.WriteAtomically(kResolvedJobName, JobToToml(*s.job));
    journal_.emplace(dir_, kJournalName, s.header->provenance.job_hash);
    for (const ManifestEntry& e : kept) journal_->Append(e);
    todo_ = Todo(s.rect, kept);
    resumed_ = s.rect.Count() - int64_t(todo_.size());
    if (s.resume) s.log("resume: " + std::to_string(resumed_) + " hogels already complete");
  }

  EntryLog* Log() override { return &*journal_; }

  std::optional<Batch> Next(int64_t finished) override {
    Cluster* cluster = setup_.cluster;
    if (!cluster) {
      if (started_) return std::nullopt;
      started_ = true;
      return Batch{todo_, setup_.rect};
    }
    if (!started_) {  // a row at a time, to whichever rank asks (rank 0 renders too)
      started_ = true;
      std::vector<std::vector<HogelIndex>> rows;
      for (const HogelIndex& h : todo_) {
        if (rows.empty() || rows.back().front().row != h.row) rows.emplace_back();
        rows.back().push_back(h);
      }
      cluster->Start(std::move(rows), &*journal_, progress_);
    }
    std::optional<std::vector<HogelIndex>> row = cluster->Next({}, finished);
    if (!row || row->empty()) return std::nullopt;
    const int r = row->front().row;
    return Batch{std::move(*row), HogelRect{0, r, setup_.header->grid_nx, r + 1}};
  }

  RunStats Finish(const RunStats& mine) override {
    std::vector<RunStats> ranks{mine};
    if (setup_.cluster) {
      for (RunStats& r : setup_.cluster->Finish(mine)) ranks.push_back(std::move(r));
    }
    // The manifest lists exactly what the journal recorded (read back from disk), then the
    // journal goes, and the shards' lists, which a resumed whole run took in.
    journal_.reset();
    const GridBounds bounds{setup_.header->grid_nx, setup_.header->grid_ny};
    std::optional<std::string> text = dir_.Read(kJournalName, MaxManifestBytes(bounds));
    if (!text) throw RuntimeError(dir_.Display(kJournalName) + ": the journal disappeared");
    const std::vector<ManifestEntry> entries =
        ParseJournal(*text, dir_.Display(kJournalName), setup_.header->provenance.job_hash, bounds);
    dir_.WriteAtomically(kManifestName, ManifestText(*setup_.header, entries));
    dir_.RemoveFile(kJournalName);
    RemoveShardLists(dir_);
    // An MPI run's stats are the job's (formats/stats_file.h), each rank's own below.
    const RunStats total = setup_.cluster ? MergeRunStats(ranks) : mine;
    nlohmann::json json = StatsToJson(total);
    if (setup_.cluster) {
      json["ranks"] = nlohmann::json::array();
      for (const RunStats& r : ranks) json["ranks"].push_back(StatsToJson(r));
    }
    dir_.WriteAtomically(kStatsName, json.dump(1) + "\n");
    return total;
  }

 private:
  SessionSetup setup_;
  Progress* progress_;
  FolderLock lock_;
  std::optional<Journal> journal_;
  bool started_ = false;
};

class ShardRun : public RunSession {
 public:
  explicit ShardRun(const SessionSetup& s)
      : RunSession(OutputDir::Open(s.job->output.dir, /*create=*/true)),
        setup_(s),
        name_(ShardName::Of(s.rect, s.header->grid_nx)),
        lock_(dir_, kLockName, LockMode::kShared) {
    CheckReservedNames(dir_);
    CheckFolderIsForShardsOf(dir_, s.header->provenance.job_hash);
    shards_ = dir_.Subfolder(kShardsDir, /*create=*/true);
    shard_lock_.emplace(*shards_, name_ + std::string(kShardLock));
    const ManifestHeader& h = *s.header;
    CheckNoOverlappingShardRuns(dir_, name_, s.rect, {h.grid_nx, h.grid_ny},
                                h.layout == Layout::kPerRow);
    StoreCache(dir_, s.cache);
    std::vector<ManifestEntry> kept;
    if (s.resume) {
      kept = ResumableEntries(dir_, h, s.rect);
      // A shard keeps (and lists again) only the files of its own rectangle.
      std::erase_if(kept, [&](const ManifestEntry& e) {
        return e.row < s.rect.row0 || e.row >= s.rect.row1 || e.col0 < s.rect.col0 ||
               e.col1 > s.rect.col1;
      });
    } else {
      CheckFirstFiles(dir_, h, s.rect);
      PrepareFreshShard(dir_, h, s.rect, name_);
    }
    dir_.WriteAtomically(ShardPath(name_, kShardJob), JobToToml(*s.job));
    journal_.emplace(dir_, ShardPath(name_, kShardJournal), h.provenance.job_hash, &h);
    for (const ManifestEntry& e : kept) journal_->Append(e);
    todo_ = Todo(s.rect, kept);
    resumed_ = s.rect.Count() - int64_t(todo_.size());
    if (s.resume) s.log("resume: " + std::to_string(resumed_) + " hogels already complete");
  }

  EntryLog* Log() override { return &*journal_; }

  std::optional<Batch> Next(int64_t) override {
    if (started_) return std::nullopt;
    started_ = true;
    return Batch{todo_, setup_.rect};
  }

  RunStats Finish(const RunStats& mine) override {
    journal_.reset();  // the journal stays: `hogel merge` writes the manifest from the shards'
    dir_.WriteAtomically(ShardPath(name_, kShardStats), StatsToJson(mine).dump(1) + "\n");
    setup_.log("shard " + name_ + " is complete; once every shard is, `hogel merge " +
               setup_.job->output.dir + "` writes the manifest");
    return mine;
  }

 private:
  SessionSetup setup_;
  std::string name_;
  FolderLock lock_;
  std::optional<OutputDir> shards_;
  std::optional<FolderLock> shard_lock_;
  std::optional<Journal> journal_;
  bool started_ = false;
};

class RankRun : public RunSession {
 public:
  // The hogels the run has left are rank 0's to hand out; this rank counts the whole grid (its
  // progress is not shown).
  explicit RankRun(const SessionSetup& s) : RunSession(WaitAndOpen(s)), setup_(s) {
    todo_ = s.rect.Hogels();
  }

  EntryLog* Log() override { return &reported_; }
  bool WritesSharedFiles() const override { return false; }

  std::optional<Batch> Next(int64_t finished) override {
    std::optional<std::vector<HogelIndex>> row = setup_.cluster->Next(reported_.Take(), finished);
    if (!row || row->empty()) return std::nullopt;
    const int r = row->front().row;
    return Batch{std::move(*row), HogelRect{0, r, setup_.header->grid_nx, r + 1}};
  }

  RunStats Finish(const RunStats& mine) override {
    setup_.cluster->Finish(mine);  // rank 0 writes the manifest and the stats of all ranks
    return mine;
  }

 private:
  // Rank 0 prepares the folder as a whole run does; the others wait for it, then open it.
  static OutputDir WaitAndOpen(const SessionSetup& s) {
    s.cluster->WaitForStart();
    return OutputDir::Open(s.job->output.dir, /*create=*/false);
  }
  SessionSetup setup_;
  EntryList reported_;  // finished files, until the next request carries them to rank 0
};

}  // namespace

std::unique_ptr<RunSession> RunSession::Open(const SessionSetup& s, Progress* progress) {
  if (s.cluster && s.shard) {
    throw InputError(
        "--shard", "an MPI run renders the whole job; shard a job or run it with mpirun, not both");
  }
  if (s.cluster && !s.cluster->Coordinator()) return std::make_unique<RankRun>(s);
  if (s.shard) return std::make_unique<ShardRun>(s);
  return std::make_unique<WholeRun>(s, progress);
}

}  // namespace hogel
