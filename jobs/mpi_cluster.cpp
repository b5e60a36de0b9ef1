#include "jobs/mpi_cluster.h"

#include <mpi.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace hogel {
namespace {

// Messages. A rank other than 0 sends kRequest ({"hogels": n, "entries": [...]}: what it finished
// since its last request) and gets kRow back (the hogels of one row, as col,row pairs; empty:
// nothing left); after its last row it sends kStats (its stats.json). Text is JSON, so every field
// is checked where it arrives like any file hogel reads.
enum Tag : int { kRequest = 1, kRow = 2, kStats = 3 };

std::string Receive(int source, int tag, MPI_Status* status) {
  MPI_Status probe;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &probe);
  int bytes = 0;
  MPI_Get_count(&probe, MPI_CHAR, &bytes);
  std::string text(size_t(bytes), '\0');
  MPI_Recv(text.data(), bytes, MPI_CHAR, probe.MPI_SOURCE, probe.MPI_TAG, MPI_COMM_WORLD, status);
  return text;
}

void Send(const std::string& text, int dest, int tag) {
  MPI_Send(text.data(), int(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

class MpiCluster : public Cluster {
 public:
  MpiCluster() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
      MPI_Finalize();
      throw RuntimeError(
          "MPI: this MPI library cannot call MPI from a second thread (MPI_THREAD_SERIALIZED), "
          "which rank 0's work queue needs");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiCluster() override {
    if (dispatcher_.joinable()) dispatcher_.join();
    MPI_Finalize();
  }

  int Rank() const override { return rank_; }
  int Size() const override { return size_; }

  void Start(std::vector<std::vector<HogelIndex>> rows, EntryLog* journal,
             Progress* progress) override {
    rows_.assign(std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
    journal_ = journal;
    progress_ = progress;
    int go = 1;
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
    dispatcher_ = std::thread([this] { Dispatch(); });
  }

  void WaitForStart() override {
    int go = 0;
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  }

  std::optional<std::vector<HogelIndex>> Next(std::vector<ManifestEntry> finished,
                                              int64_t hogels_finished) override {
    if (rank_ == 0) return Take();
    nlohmann::json request = {{"hogels", hogels_finished}, {"entries", nlohmann::json::array()}};
    for (const ManifestEntry& e : finished) request["entries"].push_back(EntryToJson(e));
    Send(request.dump(), 0, kRequest);
    MPI_Status status;
    const nlohmann::json row = nlohmann::json::parse(Receive(0, kRow, &status));
    if (row.empty()) return std::nullopt;
    std::vector<HogelIndex> hogels;
    for (const auto& h : row) hogels.push_back({h.at(0).get<int>(), h.at(1).get<int>()});
    return hogels;
  }

  std::vector<RunStats> Finish(const RunStats& mine) override {
    if (rank_ != 0) {
      Send(StatsToJson(mine).dump(), 0, kStats);
      return {};
    }
    dispatcher_.join();
    if (!dispatch_error_.empty()) throw RuntimeError(dispatch_error_);
    // The dispatcher stops early only when the run was interrupted (mpirun stops every rank once
    // one dies): the rows it had handed out may not be finished, so no manifest may be written.
    if (int(reports_.size()) != size_ - 1) {
      throw RuntimeError("MPI: " + std::to_string(size_ - 1 - int(reports_.size())) + " of the " +
                         std::to_string(size_ - 1) +
                         " other ranks did not finish (one stopped or was "
                         "killed); the files they reported are kept: run again with --resume");
    }
    return std::move(reports_);
  }

 private:
  // The next row, or nullopt when none is left or the run was interrupted.
  std::optional<std::vector<HogelIndex>> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (rows_.empty() || progress_->Cancelled()) return std::nullopt;
    std::vector<HogelIndex> row = std::move(rows_.front());
    rows_.pop_front();
    return row;
  }

  // Rank 0's second thread: answers requests until every other rank has sent its stats. It polls
  // (a blocking receive spins a core that rank 0's own rendering needs). A message it cannot read
  // (or a journal it cannot write) stops the run: rank 0 stops taking rows, and Finish throws.
  void Dispatch() {
    try {
      Serve();
    } catch (const std::exception& e) {
      dispatch_error_ = std::string("MPI: rank 0 stopped handing out rows: ") + e.what();
      // Said here: the run then ends as an interrupted one, whose message does not know why.
      std::fprintf(stderr, "hogel: error: %s\n", dispatch_error_.c_str());
      progress_->Cancel();
    }
  }

  void Serve() {
    int running = size_ - 1;
    const GridBounds any = kAnyGrid;
    while (running > 0 && !progress_->Cancelled()) {
      int ready = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &ready, &status);
      if (!ready) {
        ::usleep(500);
        continue;
      }
      const int from = status.MPI_SOURCE;
      const std::string text = Receive(from, status.MPI_TAG, &status);
      const std::string where = "MPI rank " + std::to_string(from);
      if (status.MPI_TAG == kStats) {
        reports_.push_back(StatsFromJson(nlohmann::json::parse(text), where));
        --running;
        continue;
      }
      const nlohmann::json request = nlohmann::json::parse(text);
      const auto& entries = request.at("entries");
      for (size_t i = 0; i < entries.size(); ++i) {
        journal_->Append(
            EntryFromJson(entries[i], where + ": entries[" + std::to_string(i) + "]", any));
      }
      progress_->Advance(request.at("hogels").get<int64_t>());
      nlohmann::json row = nlohmann::json::array();
      if (std::optional<std::vector<HogelIndex>> next = Take()) {
        for (const HogelIndex& h : *next) row.push_back({h.col, h.row});
      }
      Send(row.dump(), from, kRow);
    }
  }

  int rank_ = 0, size_ = 1;
  std::mutex mutex_;
  std::deque<std::vector<HogelIndex>> rows_;
  EntryLog* journal_ = nullptr;
  Progress* progress_ = nullptr;
  std::thread dispatcher_;
  std::vector<RunStats> reports_;
  std::string dispatch_error_;  // set by the dispatcher thread, read after joining it
};

}  // namespace

bool StartedByMpirun() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  return size && std::atoi(size) > 1;
}

std::unique_ptr<Cluster> StartMpi() {
  return std::make_unique<MpiCluster>();
}

void AbortMpi(int code) {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised && !finalised) MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

}  // namespace hogel
