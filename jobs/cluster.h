// A run spread over the processes of an MPI job (`mpirun -np K hogel run JOB`): the interface the
// runner sees, implemented over Open MPI in jobs/mpi_cluster.cpp (built when CMake finds MPI).
//
// Rank 0 — the coordinator — does everything a single run does to the output folder (lock,
// fresh-run removal or --resume, the journal, the manifest and stats at the end) and hands out the
// hogels a row at a time to whichever rank asks next (rank 0 renders too), so a slow rank holds
// nothing back. The other ranks render the rows they are given into the same folder and report
// each row's finished files with their next request; rank 0 journals them. A rank that dies ends
// the job (mpirun stops the others): the journal lists every file reported, and --resume
// continues. The output is the same bytes for any number of ranks.
#pragma once

#include <optional>
#include <vector>

#include "common/image.h"
#include "common/progress.h"
#include "formats/manifest.h"
#include "formats/stats_file.h"

namespace hogel {

class Cluster {
 public:
  virtual ~Cluster() = default;
  virtual int Rank() const = 0;
  virtual int Size() const = 0;
  bool Coordinator() const { return Rank() == 0; }

  // Rank 0, once the folder is ready: the hogels to render, row by row, are handed out from now on;
  // the other ranks' finished files go to `journal` and their hogels advance `progress`.
  virtual void Start(std::vector<std::vector<HogelIndex>> rows, EntryLog* journal,
                     Progress* progress) = 0;
  // The other ranks: waits until rank 0 has called Start.
  virtual void WaitForStart() = 0;
  // The next row's hogels to render, or nullopt when none are left. `finished` holds the files of
  // the hogels this rank finished since its last call (the other ranks report them here).
  virtual std::optional<std::vector<HogelIndex>> Next(std::vector<ManifestEntry> finished,
                                                      int64_t hogels_finished) = 0;
  // The other ranks: report what this rank's run cost, and return. Rank 0: returns every other
  // rank's report once all are in (after its own last Next); throws RuntimeError when the run was
  // interrupted before every rank reported (the caller then writes no manifest).
  virtual std::vector<RunStats> Finish(const RunStats& mine) = 0;
};

}  // namespace hogel
