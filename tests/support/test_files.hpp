#pragma once
// Real files for the tests of file input: a fresh folder per test under CFID_TEST_TMPDIR, whole
// file reads and writes, and the check that a load refuses its input with a cfid::Error whose
// one-line message names the file, the field and the problem.

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"

namespace cfid::testing {

/// A folder of the running test's own (`CFID_TEST_TMPDIR/Suite.Test/`), emptied on first use in
/// the test, so that tests run in parallel by ctest never share files.
inline std::string TestDir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(CFID_TEST_TMPDIR) /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  static std::string prepared;  // the test whose folder was emptied
  const std::string id = dir.string();
  if (prepared != id) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    prepared = id;
  }
  return id;
}

/// The path of `name` in TestDir() (the file is not created).
inline std::string TestPath(const std::string& name) { return TestDir() + "/" + name; }

/// Writes `contents` (any bytes) to `name` in TestDir() and returns its path.
inline std::string WriteTestFile(const std::string& name, const std::string& contents) {
  const std::string path = TestPath(name);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  if (!file) throw std::runtime_error("cannot write test file " + path);
  return path;
}

/// The bytes of the file at `path`.
inline std::string ReadTestFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot read test file " + path);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

/// The names of the entries of the folder `dir`, sorted.
inline std::vector<std::string> ListDir(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// Succeeds if `load()` throws cfid::Error with a one-line message containing every string of
/// `parts` (typically the file path, the field path and a word of the problem); fails if it
/// returns, or throws anything else.
template <typename Load>
::testing::AssertionResult ThrowsErrorWith(Load load, const std::vector<std::string>& parts) {
  try {
    load();
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "message is not one line: " << message;
    }
    for (const std::string& part : parts) {
      if (message.find(part) == std::string::npos) {
        return ::testing::AssertionFailure() << "message lacks \"" << part << "\": " << message;
      }
    }
    return ::testing::AssertionSuccess() << message;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-cfid::Error: " << e.what();
  } catch (...) {
    return ::testing::AssertionFailure() << "threw something that is not a std::exception";
  }
  return ::testing::AssertionFailure() << "did not throw";
}

// `text` with the one occurrence of `from` replaced by `to` (a test failure if `from` does not
// occur exactly once).
inline std::string ReplacedOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "\"" << from << "\" is not in the text exactly once";
    return text;
  }
  return text.replace(at, from.size(), to);
}

}  // namespace cfid::testing
