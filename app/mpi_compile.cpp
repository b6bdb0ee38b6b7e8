#include "mpi_compile.hpp"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "common/file_io.hpp"
#include "error_line.hpp"

namespace cfid::app {
namespace {

// MPI_Init on construction, MPI_Finalize once (on Finalize or destruction, so also when an
// exception leaves the compile).
class MpiSession {
 public:
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  MpiSession(MpiSession&&) = delete;
  MpiSession& operator=(MpiSession&&) = delete;

  MpiSession() {
    // Rank 0 compiles on a second thread while its main thread serves the other ranks.
    int provided = MPI_THREAD_SINGLE;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
      throw Error("cannot start MPI (MPI_Init_thread failed)");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (provided < MPI_THREAD_FUNNELED) {
      Finalize();
      throw Error("this MPI library does not support threads (MPI_THREAD_FUNNELED), which cfid compile needs");
    }
  }
  ~MpiSession() { Finalize(); }
  void Finalize() {
    if (active_) MPI_Finalize();
    active_ = false;
  }
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool active_ = true;
};

// A failure on one rank, ordered by `key`: the index of the formation that failed, or
// kNoFormation for one of a step that compiles none (each step is agreed on by itself, so the
// two never compete).
struct Failure {
  std::uint64_t key;
  int exit_status;  // 2: bad input (cfid::Error, out of memory); 3: a bug
  std::string message;
};

constexpr std::uint64_t kNoFormation = 0;
constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();

// The failure the exception in flight stands for, as main() would report it.
Failure Caught(std::uint64_t key) {
  try {
    throw;
  } catch (const Error& e) {
    return Failure{key, 2, e.what()};
  } catch (const std::bad_alloc&) {
    return Failure{key, 2, "out of memory"};
  } catch (const std::exception& e) {
    return Failure{key, 3, e.what()};
  } catch (...) {
    return Failure{key, 3, "an exception that is not a std::exception"};
  }
}

// Runs `step`; a cfid failure inside it is kept in `failure` (the earliest key wins).
template <typename Step>
void Try(std::optional<Failure>& failure, std::uint64_t key, Step step) {
  try {
    step();
  } catch (...) {
    Failure caught = Caught(key);
    if (!failure.has_value() || caught.key < failure->key) failure = std::move(caught);
  }
}

// Collective: if any rank failed, the failure of lowest key (then lowest rank) travels to rank
// 0, which prints its one line (the line a one-process compile prints) before any rank ends, for
// mpirun may stop the whole job at the first nonzero exit; then every rank finalises MPI and
// exits with its status.
void Agree(MpiSession& mpi, const std::optional<Failure>& failure) {
  const std::uint64_t mine = failure.has_value() ? failure->key : kNone;
  std::uint64_t first = kNone;
  MPI_Allreduce(&mine, &first, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
  if (first == kNone) return;
  const int candidate = mine == first ? mpi.rank() : mpi.size();
  int reporter = 0;
  MPI_Allreduce(&candidate, &reporter, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  Failure reported = failure.value_or(Failure{first, 2, ""});
  if (reporter != 0 && (mpi.rank() == 0 || mpi.rank() == reporter)) {
    if (mpi.rank() == reporter) {
      MPI_Send(&reported.exit_status, 1, MPI_INT, 0, 0, MPI_COMM_WORLD);
      MPI_Send(reported.message.data(), static_cast<int>(reported.message.size()), MPI_CHAR, 0, 1, MPI_COMM_WORLD);
    } else {
      MPI_Recv(&reported.exit_status, 1, MPI_INT, reporter, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Status status;
      MPI_Probe(reporter, 1, MPI_COMM_WORLD, &status);
      int length = 0;
      MPI_Get_count(&status, MPI_CHAR, &length);
      reported.message.resize(static_cast<std::size_t>(length));
      MPI_Recv(reported.message.data(), length, MPI_CHAR, reporter, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
  }
  // Every rank learns the status, so all end alike.
  MPI_Bcast(&reported.exit_status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (mpi.rank() == 0) PrintErrorLine(reported.exit_status, reported.message);
  MPI_Barrier(MPI_COMM_WORLD);
  mpi.Finalize();
  std::exit(reported.exit_status);
}

// Completes `request` without spinning: OpenMPI's blocking calls poll at full speed, which on a
// busy or oversubscribed machine takes the core from ranks still compiling.
void Await(MPI_Request& request, std::chrono::microseconds poll) {
  int done = 0;
  MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  while (done == 0) {
    std::this_thread::sleep_for(poll);
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  }
}

// Returns once every rank has called it; a millisecond's sleep between tests costs nothing
// beside compiles of seconds.
void WaitForAllRanks() {
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  Await(request, std::chrono::milliseconds(1));
}

// MPI counts are int: a larger message must be refused, not truncated.
int Count(std::size_t items) {
  CFID_THROW_UNLESS(items <= static_cast<std::size_t>(INT_MAX),
                    "the compiled formations are too large for one MPI message (over 2^31 items); start more ranks");
  return static_cast<int>(items);
}

// The offset of each rank's part in the concatenation of parts of `counts` items.
std::vector<int> Offsets(const std::vector<int>& counts) {
  std::vector<int> offsets(counts.size());
  std::size_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    offsets[r] = Count(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  return offsets;
}

// The concatenation `all` cut into each rank's part.
std::vector<std::string> Parts(const std::string& all, const std::vector<int>& counts, const std::vector<int>& offsets) {
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    parts.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(counts[r])));
  }
  return parts;
}

// Every rank's bytes on every rank, in rank order.
std::vector<std::string> AllGather(const std::string& mine, int ranks) {
  const int my_count = Count(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(ranks));
  MPI_Allgather(&my_count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  const std::vector<int> offsets = Offsets(counts);
  std::string all(counts.empty() ? 0 : static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(counts.back()), '\0');
  MPI_Allgatherv(mine.data(), my_count, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR,
                 MPI_COMM_WORLD);
  return Parts(all, counts, offsets);
}

// Every rank's items on rank 0 (`all`, in rank order, and each rank's count); empty elsewhere.
template <typename Items>
void GatherToRoot(const Items& mine, MPI_Datatype type, int ranks, int rank, Items& all, std::vector<int>& counts) {
  const int my_count = Count(mine.size());
  counts.assign(rank == 0 ? static_cast<std::size_t>(ranks) : 0, 0);
  MPI_Gather(&my_count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  const std::vector<int> offsets = Offsets(counts);
  all.resize(counts.empty() ? 0 : static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(counts.back()));
  MPI_Gatherv(mine.data(), my_count, type, all.data(), counts.data(), offsets.data(), type, 0, MPI_COMM_WORLD);
}

// Each rank's items (of the formations it owns, in file order) in file order: item i from the
// part of rank owner[i].
template <typename Part>
std::vector<typename Part::value_type> InFileOrder(const std::vector<std::uint32_t>& owner, std::vector<Part> parts) {
  std::vector<std::size_t> taken(parts.size(), 0);
  std::vector<typename Part::value_type> items;
  items.reserve(owner.size());
  for (const std::uint32_t r : owner) items.push_back(std::move(parts.at(r).at(taken.at(r)++)));
  return items;
}

constexpr int kRequestTag = 10;  // a rank asks rank 0 for a formation: 1 if it failed, else 0
constexpr int kIndexTag = 11;    // rank 0's answer: a formation's index, or n for "none left"

// Rank 0 hands the formations out one at a time, in file order, to whichever rank asks next
// (itself included), as `--jobs` does: formations differ in cost by up to 100x, so a fixed split
// leaves a rank idle at the end (0.8 s of 10 for the 233 peg formations on 2 ranks). Rank 0's
// main thread serves the requests (the only thread that calls MPI: MPI_THREAD_FUNNELED) while a
// second thread compiles its own share. The main thread probes every millisecond: each wake-up
// costs about 30 µs of CPU on this virtual machine (3% of rank 0's core; at 0.2 ms it was 7%),
// and a request waits half a millisecond on average, under 1% of a formation's compile. After
// a failure nothing more is handed out, and since every index below the failing one went out
// before it, the agreed failure is the first in file order, as in one process.
// Returns every rank's owner of each formation (n if none compiled it), the same on all ranks.
std::vector<std::uint32_t> CompileHandedOut(MpiSession& mpi, const std::vector<ContactFormation>& hypotheses,
                                            const CompileOptions& options, FormationShare& share,
                                            std::optional<Failure>& failure) {
  const std::size_t n = hypotheses.size();
  const auto none = static_cast<std::uint64_t>(n);
  std::vector<std::uint32_t> owner(n, static_cast<std::uint32_t>(n));
  if (mpi.rank() != 0) {
    for (;;) {
      std::uint64_t index = none;
      MPI_Request answer;
      MPI_Irecv(&index, 1, MPI_UINT64_T, 0, kIndexTag, MPI_COMM_WORLD, &answer);
      std::uint64_t request = failure.has_value() ? 1 : 0;
      MPI_Send(&request, 1, MPI_UINT64_T, 0, kRequestTag, MPI_COMM_WORLD);
      Await(answer, std::chrono::microseconds(100));
      if (index >= none) break;
      Try(failure, index, [&] { share.Compile(hypotheses[index], index, options); });
    }
  } else {
    std::atomic<std::uint64_t> next{0};
    std::atomic<bool> stopped{false};
    std::atomic<std::size_t> compiled_here{0};
    std::atomic<std::uint64_t> last_here{none};
    std::atomic<bool> compiler_done{false};
    const auto take = [&]() -> std::uint64_t {
      if (stopped.load()) return none;
      return std::min(next.fetch_add(1), none);
    };
    // A request after the first from a rank means it finished the formation it held.
    std::vector<std::uint64_t> holding(static_cast<std::size_t>(mpi.size()), none);
    std::thread compiler([&] {
      for (std::uint64_t i = take(); i < none; i = take()) {
        owner[i] = 0;
        Try(failure, i, [&] { share.Compile(hypotheses[i], i, options); });
        if (failure.has_value()) stopped.store(true);
        last_here.store(i);
        compiled_here.fetch_add(1);
      }
      compiler_done.store(true);
    });
    std::size_t compiled_elsewhere = 0;
    std::size_t seen_here = 0;
    std::size_t seen_elsewhere = 0;
    std::uint64_t last_done = none;
    int finished = 0;  // ranks told that none are left
    try {
      // Whether the compiler was done is read before its count, so that its last formation is
      // reported before the loop ends.
      for (bool compiler_was_done = false; finished < mpi.size() - 1 || !compiler_was_done;) {
        compiler_was_done = compiler_done.load();
        int waiting = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &waiting, &status);
        if (waiting != 0) {
          std::uint64_t request = 0;
          MPI_Recv(&request, 1, MPI_UINT64_T, status.MPI_SOURCE, kRequestTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          if (request != 0) stopped.store(true);
          std::uint64_t& held = holding[static_cast<std::size_t>(status.MPI_SOURCE)];
          if (held < none) {
            ++compiled_elsewhere;
            last_done = held;
          }
          held = take();
          if (held < none) owner[held] = static_cast<std::uint32_t>(status.MPI_SOURCE);
          MPI_Send(&held, 1, MPI_UINT64_T, status.MPI_SOURCE, kIndexTag, MPI_COMM_WORLD);
          if (held >= none) ++finished;
        } else {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        const std::size_t here = compiled_here.load();
        if (here != seen_here) last_done = last_here.load();
        if ((here != seen_here || compiled_elsewhere != seen_elsewhere) && options.progress) {
          options.progress(here + compiled_elsewhere, n, hypotheses[last_done].name());
        }
        seen_here = here;
        seen_elsewhere = compiled_elsewhere;
      }
    } catch (...) {
      // A joinable thread's destructor would end the process before the job can be aborted.
      stopped.store(true);
      compiler.join();
      throw;
    }
    compiler.join();
  }
  WaitForAllRanks();
  MPI_Bcast(owner.data(), Count(owner.size()), MPI_UINT32_T, 0, MPI_COMM_WORLD);
  return owner;
}

// The compile itself. A failure inside Try is agreed on by all ranks at the next Agree; the
// collectives stay outside Try, since a rank that failed before one would leave the others
// waiting in it: such a failure leaves this function and aborts the job (CompileOnMpiRanks).
void CompileShared(MpiSession& mpi, const std::string& hypotheses_path, const std::string& output,
                   const CompileOptions& options) {
  const auto ranks = static_cast<std::size_t>(mpi.size());
  const auto rank = static_cast<std::size_t>(mpi.rank());
  std::optional<Failure> failure;

  // Every rank reads the hypotheses (from a path all nodes see) and checks them, so a bad file
  // is reported once, by rank 0, before any conversion; so is an output rank 0 cannot write.
  std::vector<ContactFormation> hypotheses;
  Try(failure, kNoFormation, [&] {
    CFID_THROW_UNLESS(options.jobs == 1, "--jobs cannot be combined with MPI: each rank compiles on one "
                                         "core, so start one rank per core instead");
    hypotheses = LoadHypotheses(hypotheses_path);
    if (rank == 0) internal::CheckWritableBeside(output);  // the rank that writes it, at the end
    CheckCompileInput(hypotheses, options);
  });
  Agree(mpi, failure);

  FormationShare share;
  const std::vector<std::uint32_t> owner = CompileHandedOut(mpi, hypotheses, options, share, failure);
  Agree(mpi, failure);

  // Every formation's cone dimension on every rank, a byte each: of the formations the other
  // ranks compiled the nesting needs no more, so no rank but the one that writes holds them all.
  const std::vector<int> my_dimensions = ConeDimensions(share.formations());
  const std::vector<std::string> dimension_parts =
      AllGather(std::string(my_dimensions.begin(), my_dimensions.end()), mpi.size());
  std::vector<int> dimensions;
  Try(failure, kNoFormation, [&] {
    for (const char d : InFileOrder(owner, dimension_parts)) dimensions.push_back(d);
  });
  Agree(mpi, failure);

  // Each rank's nesting columns, as (formation, count, formations inside it ...), to rank 0.
  std::vector<std::uint32_t> columns;
  Try(failure, kNoFormation, [&] {
    const std::vector<std::vector<std::uint32_t>> nested = share.NestedIn(hypotheses, dimensions);
    for (std::size_t k = 0; k < nested.size(); ++k) {
      columns.push_back(static_cast<std::uint32_t>(share.indices()[k]));
      columns.push_back(static_cast<std::uint32_t>(nested[k].size()));
      columns.insert(columns.end(), nested[k].begin(), nested[k].end());
    }
  });
  Agree(mpi, failure);
  std::vector<std::uint32_t> gathered;
  std::vector<int> column_counts;
  GatherToRoot(columns, MPI_UINT32_T, mpi.size(), mpi.rank(), gathered, column_counts);
  // The compiled formations, in the library file's records, to rank 0, which writes the library.
  std::string records;
  std::vector<int> record_counts;
  GatherToRoot(SerializeFormations(share.formations()), MPI_CHAR, mpi.size(), mpi.rank(), records, record_counts);

  Try(failure, kNoFormation, [&] {
    if (rank != 0) return;
    const std::vector<std::string> parts = Parts(records, record_counts, Offsets(record_counts));
    std::vector<std::vector<CompiledFormation>> received;
    for (std::size_t r = 0; r < ranks; ++r) {
      received.push_back(ParseFormations(parts[r], "formations from MPI rank " + std::to_string(r)));
    }
    std::vector<CompiledFormation> all = InFileOrder(owner, std::move(received));
    std::vector<std::vector<std::uint32_t>> nested_in(hypotheses.size());
    for (std::size_t at = 0; at < gathered.size();) {
      const std::uint32_t j = gathered[at];
      const std::uint32_t count = gathered[at + 1];
      nested_in.at(j).assign(gathered.begin() + static_cast<std::ptrdiff_t>(at + 2),
                             gathered.begin() + static_cast<std::ptrdiff_t>(at + 2 + count));
      at += 2 + count;
    }
    AssembleLibrary(std::move(all), nested_in, options.dominant_share).Save(output);
  });
  Agree(mpi, failure);
}

}  // namespace

void CompileOnMpiRanks(const std::string& hypotheses_path, const std::string& output, const CompileOptions& options) {
  MpiSession mpi;
  try {
    CompileShared(mpi, hypotheses_path, output, options);
  } catch (...) {
    // A failure outside the agreed steps: the other ranks may be waiting for this one.
    const Failure failure = Caught(kNoFormation);
    PrintErrorLine(failure.exit_status, failure.message);
    MPI_Abort(MPI_COMM_WORLD, failure.exit_status);
  }
}

}  // namespace cfid::app
