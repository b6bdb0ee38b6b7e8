#pragma once
// One run of qhull (the reentrant C library), shared by the polyhedra of scenes (3-d hulls) and
// the floating conversion of cones (hulls in up to 6 dimensions). It owns qhull's state and the
// memory stream that takes its messages, so that nothing reaches stderr and everything is freed
// on every path: qh_new_qhull catches its own errors and returns a code, and nothing here calls
// the qhull functions that would exit instead.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

// qhull's C headers do not declare C linkage themselves. The C++ forms of the standard headers
// they include come first, so that the extern block does not open them.
#include <cctype>
#include <cfloat>
#include <climits>
#include <csetjmp>
#include <cstring>
#include <ctime>
extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace cfid::internal {

class QhullRun {
 public:
  QhullRun() : messages_(open_memstream(&text_, &size_)) {
    if (messages_ == nullptr) throw std::bad_alloc();
    qh_zero(&qh_, messages_);
  }
  ~QhullRun() {
    qh_freeqhull(&qh_, !qh_ALL);
    int long_blocks = 0;
    int long_bytes = 0;
    qh_memfreeshort(&qh_, &long_blocks, &long_bytes);
    std::fclose(messages_);
    std::free(text_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  // The hull of the points (`dimension` coordinates each, one after the other) with qhull's
  // `options` (starting "qhull"). Returns qhull's exit code (qh_ERRnone on success).
  int Run(int dimension, std::vector<coordT>& coordinates, const std::string& options) {
    std::vector<char> text(options.begin(), options.end());
    text.push_back('\0');
    return qh_new_qhull(&qh_, dimension, static_cast<int>(coordinates.size() / dimension), coordinates.data(),
                        False, text.data(), nullptr, messages_);
  }

  // qhull's error line (`QH6154 Qhull precision error: ...`). Precision warnings may come before
  // it, and advice for qhull's command-line users after it.
  std::string ErrorLine() {
    std::fflush(messages_);
    const std::string text(text_, size_);
    std::string first;
    for (std::size_t start = 0; start < text.size();) {
      const std::size_t end = std::min(text.find('\n', start), text.size());
      const std::string line = text.substr(start, end - start);
      if (line.rfind("QH", 0) == 0 && line.find(" error") != std::string::npos) return line;
      if (first.empty()) first = line;
      start = end + 1;
    }
    return first.empty() ? "no message" : first;
  }

  qhT* qh() { return &qh_; }

 private:
  char* text_ = nullptr;
  std::size_t size_ = 0;
  FILE* messages_;
  qhT qh_;
};

}  // namespace cfid::internal
