#include "offline/parallel_compile.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>

#include "cfid/common/error.hpp"

namespace cfid::internal {
namespace {

// What a message between the compiling process and a worker carries.
enum class Kind : std::uint8_t {
  kCompile,         // to a worker: compile the hypothesis at `index`
  kNest,            // to a worker: the payload is every formation's cone dimension, a byte each;
                    // decide your nesting columns
  kCompiled,        // from a worker: the payload is the formation at `index` (one record)
  kNested,          // from a worker: the payload is its columns (index, count, indices ...)
  kInputError,      // from a worker: cfid::Error at `index`; the payload is its message
  kOutOfMemory,     // from a worker: std::bad_alloc at `index`
  kInternalError,   // from a worker: any other exception at `index`; the payload is its message
};

struct Message {
  Kind kind = Kind::kCompile;
  std::uint64_t index = 0;
  std::string payload;
};

// The header travels as raw bytes: both ends are the same binary on the same machine.
struct Header {
  Kind kind;
  std::uint64_t index;
  std::uint64_t size;
};

bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    // send, not write: MSG_NOSIGNAL turns a vanished peer into EPIPE instead of a SIGPIPE
    // that would end the process.
    const ssize_t n = send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// False at the end of the stream (the peer closed it or died) or on a read error.
bool ReadAll(int fd, char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = read(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool Send(int fd, Kind kind, std::uint64_t index, const std::string& payload = {}) {
  Header header;
  std::memset(&header, 0, sizeof header);  // the padding too: every byte sent is defined
  header.kind = kind;
  header.index = index;
  header.size = payload.size();
  return WriteAll(fd, reinterpret_cast<const char*>(&header), sizeof header) &&
         WriteAll(fd, payload.data(), payload.size());
}

bool Receive(int fd, Message& message) {
  Header header{};
  if (!ReadAll(fd, reinterpret_cast<char*>(&header), sizeof header)) return false;
  message.kind = header.kind;
  message.index = header.index;
  message.payload.resize(header.size);
  return ReadAll(fd, message.payload.data(), message.payload.size());
}

void AppendU32(std::string& out, std::uint32_t v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::uint32_t ReadU32(const std::string& in, std::size_t& offset) {
  CFID_DEMAND(in.size() - offset >= sizeof(std::uint32_t));
  std::uint32_t v;
  std::memcpy(&v, in.data() + offset, sizeof v);
  offset += sizeof v;
  return v;
}

// Sends an exception thrown at `index` to the compiling process, as it will rethrow it.
bool SendFailure(int fd, std::uint64_t index) {
  try {
    throw;
  } catch (const Error& e) {
    return Send(fd, Kind::kInputError, index, e.what());
  } catch (const std::bad_alloc&) {
    return Send(fd, Kind::kOutOfMemory, index);
  } catch (const std::exception& e) {
    return Send(fd, Kind::kInternalError, index, e.what());
  }
}

// A worker's life: compile what it is handed, then its nesting columns, until the compiling
// process closes the connection. Never returns.
[[noreturn]] void RunWorker(int fd, const std::vector<ContactFormation>& hypotheses, const CompileOptions& options) {
  FormationShare share;
  Message message;
  bool ok = true;
  while (ok && Receive(fd, message)) {
    if (message.kind == Kind::kCompile) {
      const std::size_t index = message.index;
      try {
        share.Compile(hypotheses[index], index, options);
        ok = Send(fd, Kind::kCompiled, index, SerializeFormations({share.formations().back()}));
      } catch (...) {
        ok = SendFailure(fd, index);
      }
    } else {
      try {
        const std::vector<int> dimensions(message.payload.begin(), message.payload.end());
        const std::vector<std::vector<std::uint32_t>> nested = share.NestedIn(hypotheses, dimensions);
        std::string columns;
        for (std::size_t k = 0; k < nested.size(); ++k) {
          AppendU32(columns, static_cast<std::uint32_t>(share.indices()[k]));
          AppendU32(columns, static_cast<std::uint32_t>(nested[k].size()));
          for (std::uint32_t i : nested[k]) AppendU32(columns, i);
        }
        ok = Send(fd, Kind::kNested, 0, columns);
      } catch (...) {
        ok = SendFailure(fd, std::numeric_limits<std::uint64_t>::max());
      }
    }
  }
  // _exit, not exit: the worker is a copy of the compiling process, whose buffered output and
  // exit handlers are not the worker's to run.
  _exit(ok ? 0 : 1);
}

// The worker processes, ended (and reaped) when the pool goes: cleanly when the compile is
// done, at once (SIGKILL) when it is abandoned on an error.
class WorkerPool {
 public:
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  WorkerPool(WorkerPool&&) = delete;
  WorkerPool& operator=(WorkerPool&&) = delete;

  WorkerPool(std::size_t count, const std::vector<ContactFormation>& hypotheses, const CompileOptions& options) {
    workers_.reserve(count);
    const pid_t parent = getpid();
    for (std::size_t w = 0; w < count; ++w) {
      int fds[2];
      if (socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) {
        throw Error(std::string("cannot start compile workers: socketpair: ") + std::strerror(errno));
      }
      const pid_t pid = fork();
      if (pid < 0) {
        const int error = errno;
        close(fds[0]);
        close(fds[1]);
        throw Error(std::string("cannot start compile workers: fork: ") + std::strerror(error));
      }
      if (pid == 0) {
#ifdef __linux__
        prctl(PR_SET_PDEATHSIG, SIGKILL);  // a worker does not outlive an interrupted compile
#endif
        // A compiling process killed before prctl took effect sent no signal: its worker sees a
        // new parent instead, and ends before any work, with nothing to report (status 0).
        // (Elsewhere, a worker sees the end of its connection, once it reads.)
        if (getppid() != parent) _exit(0);
        close(fds[0]);
        // The other workers' connections, inherited: holding them would keep those workers
        // from seeing the compiling process close them.
        for (const Worker& other : workers_) close(other.fd);
        RunWorker(fds[1], hypotheses, options);
      }
      close(fds[1]);
      workers_.push_back(Worker{pid, fds[0]});
    }
  }

  ~WorkerPool() {
    for (Worker& w : workers_) {
      if (!finished_) kill(w.pid, SIGKILL);
      close(w.fd);
    }
    for (Worker& w : workers_) {
      while (waitpid(w.pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
  }

  [[nodiscard]] std::size_t size() const { return workers_.size(); }
  [[nodiscard]] int fd(std::size_t w) const { return workers_[w].fd; }
  void Finish() { finished_ = true; }

  // The worker's next message; a worker that is gone is a bug or a kill from outside.
  Message Next(std::size_t w, const std::string& doing) {
    Message message;
    if (!Receive(workers_[w].fd, message)) {
      throw std::runtime_error("a compile worker process ended unexpectedly while " + doing);
    }
    return message;
  }
  void Post(std::size_t w, Kind kind, std::uint64_t index, const std::string& payload, const std::string& doing) {
    if (!Send(workers_[w].fd, kind, index, payload)) {
      throw std::runtime_error("a compile worker process ended unexpectedly while " + doing);
    }
  }

 private:
  struct Worker {
    pid_t pid;
    int fd;
  };
  std::vector<Worker> workers_;
  bool finished_ = false;
};

struct Failure {
  Kind kind;
  std::uint64_t index;
  std::string message;
};

[[noreturn]] void Rethrow(const Failure& failure) {
  if (failure.kind == Kind::kInputError) throw Error(failure.message);
  if (failure.kind == Kind::kOutOfMemory) throw std::bad_alloc();
  throw std::runtime_error(failure.message);
}

bool IsFailure(Kind kind) {
  return kind == Kind::kInputError || kind == Kind::kOutOfMemory || kind == Kind::kInternalError;
}

}  // namespace

Library CompileInProcesses(const std::vector<ContactFormation>& hypotheses, const CompileOptions& options) {
  const std::size_t n = hypotheses.size();
  WorkerPool pool(std::min<std::size_t>(options.jobs, n), hypotheses, options);
  std::vector<std::optional<CompiledFormation>> compiled(n);
  std::vector<std::size_t> working_on(pool.size());
  std::vector<bool> busy(pool.size(), false);
  std::vector<bool> owns_some(pool.size(), false);
  std::optional<Failure> failure;  // the one of lowest index so far
  std::size_t next = 0;
  std::size_t done = 0;
  const auto hand_out = [&](std::size_t w) {
    // Formations go out in file order and none after a failure, so every formation before the
    // first failing one is compiled (or fails itself) and that failure is the serial compile's.
    if (failure.has_value() || next == n) return;
    working_on[w] = next;
    busy[w] = true;
    pool.Post(w, Kind::kCompile, next, {}, "compiling hypothesis '" + hypotheses[next].name() + "'");
    ++next;
  };
  for (std::size_t w = 0; w < pool.size(); ++w) hand_out(w);

  std::vector<pollfd> polled;
  std::vector<std::size_t> polled_worker;
  while (std::find(busy.begin(), busy.end(), true) != busy.end()) {
    polled.clear();
    polled_worker.clear();
    for (std::size_t w = 0; w < pool.size(); ++w) {
      if (!busy[w]) continue;
      polled.push_back(pollfd{pool.fd(w), POLLIN, 0});
      polled_worker.push_back(w);
    }
    if (poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("cannot wait for the compile workers: poll: ") + std::strerror(errno));
    }
    for (std::size_t p = 0; p < polled.size(); ++p) {
      if (polled[p].revents == 0) continue;
      const std::size_t w = polled_worker[p];
      const std::size_t index = working_on[w];
      Message message = pool.Next(w, "compiling hypothesis '" + hypotheses[index].name() + "'");
      busy[w] = false;
      CFID_DEMAND(message.index == index);
      if (IsFailure(message.kind)) {
        if (!failure.has_value() || index < failure->index) {
          failure = Failure{message.kind, index, std::move(message.payload)};
        }
      } else {
        CFID_DEMAND(message.kind == Kind::kCompiled);
        std::vector<CompiledFormation> one = ParseFormations(message.payload, "a compile worker's result");
        CFID_DEMAND(one.size() == 1);
        compiled[index].emplace(std::move(one.front()));
        owns_some[w] = true;
        ++done;
        if (options.progress) options.progress(done, n, hypotheses[index].name());
      }
      hand_out(w);
    }
  }
  if (failure.has_value()) Rethrow(*failure);

  std::vector<CompiledFormation> formations;
  formations.reserve(n);
  for (std::optional<CompiledFormation>& f : compiled) formations.push_back(std::move(*f));
  // A worker has the hypotheses (the parent's, forked) and its own formations: of the others'
  // the nesting needs only their dimensions.
  const std::vector<int> cone_dimensions = ConeDimensions(formations);
  const std::string dimensions(cone_dimensions.begin(), cone_dimensions.end());
  const std::string doing = "deciding the nesting of the cones";
  for (std::size_t w = 0; w < pool.size(); ++w) {
    if (owns_some[w]) pool.Post(w, Kind::kNest, 0, dimensions, doing);
  }
  std::vector<std::vector<std::uint32_t>> nested_in(n);
  for (std::size_t w = 0; w < pool.size(); ++w) {
    if (!owns_some[w]) continue;
    Message message = pool.Next(w, doing);
    if (IsFailure(message.kind)) {
      Rethrow(Failure{message.kind, message.index, std::move(message.payload)});
    }
    CFID_DEMAND(message.kind == Kind::kNested);
    std::size_t offset = 0;
    while (offset < message.payload.size()) {
      const std::uint32_t j = ReadU32(message.payload, offset);
      const std::uint32_t count = ReadU32(message.payload, offset);
      CFID_DEMAND(j < n);
      nested_in[j].resize(count);
      for (std::uint32_t& i : nested_in[j]) i = ReadU32(message.payload, offset);
    }
  }
  pool.Finish();
  return AssembleLibrary(std::move(formations), nested_in, options.dominant_share);
}

}  // namespace cfid::internal
