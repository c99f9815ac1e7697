#include "rtmanip/io/output.hpp"

#include "rtmanip/io/scenario.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace rtmanip::io {

namespace {
std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return tmp;
}
}  // namespace

AtomicFileSet::~AtomicFileSet() {
  for (const auto& [tmp, final_path] : staged_) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
}

void AtomicFileSet::stage(const std::filesystem::path& path, const std::string& contents) {
  std::error_code ec;
  if (path.has_parent_path()) {
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec)
      throw std::runtime_error("cannot create directory " + path.parent_path().string() + ": " +
                               ec.message());
  }
  const std::filesystem::path tmp = temporary_beside(path);
  staged_.emplace_back(tmp, path);
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  out << contents;
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + tmp.string());
}

std::vector<std::filesystem::path> AtomicFileSet::commit() {
  std::vector<std::filesystem::path> done;
  for (const auto& [tmp, final_path] : staged_) {
    std::error_code ec;
    std::filesystem::rename(tmp, final_path, ec);
    if (ec)
      throw std::runtime_error("cannot rename " + tmp.string() + " to " + final_path.string() +
                               ": " + ec.message());
    done.push_back(final_path);
  }
  staged_.clear();
  return done;
}

// ---------------------------------------------------------------------------------------
// Temporary files to remove on a signal: a fixed table of paths, so the handler only reads
// memory and calls unlink() (async-signal-safe).
namespace {
constexpr std::size_t kMaxLive = 64;
constexpr std::size_t kMaxPath = 4096;
struct LiveTable {
  std::array<std::array<char, kMaxPath>, kMaxLive> path{};
  std::array<std::atomic<bool>, kMaxLive> used{};
};
LiveTable& live() {
  static LiveTable t;
  return t;
}
std::mutex& live_mutex() {
  static std::mutex m;
  return m;
}
int track(const std::filesystem::path& p) {
  const std::string s = p.string();
  if (s.size() + 1 > kMaxPath) return -1;
  std::lock_guard<std::mutex> lock(live_mutex());
  for (std::size_t i = 0; i < kMaxLive; ++i) {
    if (!live().used[i].load()) {
      std::memcpy(live().path[i].data(), s.c_str(), s.size() + 1);
      live().used[i].store(true);
      return static_cast<int>(i);
    }
  }
  return -1;
}
void untrack(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(live_mutex());
  live().used[static_cast<std::size_t>(slot)].store(false);
}
extern "C" void remove_live_and_exit(int sig) {
  for (std::size_t i = 0; i < kMaxLive; ++i) {
    if (live().used[i].load()) ::unlink(live().path[i].data());
  }
  std::signal(sig, SIG_DFL);
  ::_exit(128 + sig);
}
}  // namespace

void install_cleanup_handlers() {
  (void)live();
  std::signal(SIGINT, remove_live_and_exit);
  std::signal(SIGTERM, remove_live_and_exit);
}

void prepare_output_directory(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw std::invalid_argument("'" + dir.string() + "' exists and is not a directory");
  } else {
    fs::create_directories(dir, ec);
    if (ec)
      throw std::invalid_argument("cannot create directory '" + dir.string() +
                                  "': " + ec.message());
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw std::invalid_argument("directory '" + dir.string() + "' is not writable");
}

CsvStream::CsvStream(const std::filesystem::path& tmp, std::vector<std::string> columns)
    : tmp_(tmp), columns_(std::move(columns)), buffer_(1 << 20) {
  if (tmp_.empty()) return;  // a discarding set: rows are counted, not written
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + tmp_.string());
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  std::string head;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) head += ',';
    head += columns_[i];
  }
  head += '\n';
  std::fputs(head.c_str(), file_);
}

CsvStream::CsvStream(std::vector<std::string> columns, std::vector<double>* values)
    : columns_(std::move(columns)), memory_(values) {}

CsvStream::~CsvStream() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvStream::expect_rows(long rows) {
  // At most 2^24 values (128 MiB) set aside up front; a longer table grows as it fills.
  constexpr long kMaxReserved = long{1} << 24;
  if (memory_ == nullptr || rows <= capacity_ || columns_.empty()) return;
  reserve_rows(std::min(rows, std::max(1L, kMaxReserved / static_cast<long>(columns_.size()))));
}

void CsvStream::reserve_rows(long rows) {
  const std::size_t nc = columns_.size(), old_cap = static_cast<std::size_t>(capacity_),
                    cap = static_cast<std::size_t>(rows), used = static_cast<std::size_t>(rows_);
  std::vector<double> grown(nc * cap);
  for (std::size_t c = 0; c < nc; ++c)
    std::copy_n(memory_->begin() + static_cast<std::ptrdiff_t>(c * old_cap), used,
                grown.begin() + static_cast<std::ptrdiff_t>(c * cap));
  memory_->swap(grown);
  capacity_ = rows;
}

void CsvStream::pack() {
  if (memory_ == nullptr) return;
  const std::size_t nc = columns_.size(), cap = static_cast<std::size_t>(capacity_),
                    used = static_cast<std::size_t>(rows_);
  if (used < cap) {
    double* d = memory_->data();
    for (std::size_t c = 1; c < nc; ++c) std::copy_n(d + c * cap, used, d + c * used);
  }
  memory_->resize(nc * used);
  capacity_ = rows_;
}

void CsvStream::write_row(const double* values, std::size_t n) {
  if (memory_ != nullptr) {
    if (rows_ == capacity_) reserve_rows(std::max(2 * capacity_, 1024L));
    const std::size_t cap = static_cast<std::size_t>(capacity_),
                      r = static_cast<std::size_t>(rows_);
    double* d = memory_->data();
    for (std::size_t c = 0; c < n && c < columns_.size(); ++c) d[c * cap + r] = values[c];
  }
  ++rows_;
  if (file_ == nullptr) return;
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    if (i) std::fputc(',', file_);
    const int len = std::snprintf(buf, sizeof buf, "%.17g", values[i]);
    std::fwrite(buf, 1, static_cast<std::size_t>(len), file_);
  }
  std::fputc('\n', file_);
}

void CsvStream::close() {
  if (file_ == nullptr) return;
  const bool bad = std::ferror(file_) != 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (bad || rc != 0) throw std::runtime_error("cannot write " + tmp_.string());
}

OutputSet::OutputSet(std::filesystem::path directory) : dir_(std::move(directory)) {}
OutputSet::OutputSet(InMemory) : in_memory_(true) {}

OutputSet::~OutputSet() {
  for (auto& e : entries_) {
    e.stream.reset();
    if (e.tmp.empty()) continue;
    std::error_code ec;
    std::filesystem::remove(e.tmp, ec);
    untrack(e.slot);
  }
}

CsvStream& OutputSet::stream(const std::string& file_name, std::vector<std::string> columns) {
  if (in_memory_) {
    Entry e;
    e.memory = std::make_unique<MemoryOutput>();
    e.memory->file_name = file_name;
    e.memory->columns = columns;
    entries_.push_back(std::move(e));
    entries_.back().stream.reset(
        new CsvStream(std::move(columns), &entries_.back().memory->values));
    return *entries_.back().stream;
  }
  if (dir_.empty()) {
    Entry e;
    entries_.push_back(std::move(e));
    entries_.back().stream.reset(new CsvStream({}, std::move(columns)));
    return *entries_.back().stream;
  }
  Entry e;
  e.final_path = dir_ / file_name;
  e.tmp = temporary_beside(e.final_path);
  e.slot = track(e.tmp);
  entries_.push_back(std::move(e));
  entries_.back().stream.reset(new CsvStream(entries_.back().tmp, std::move(columns)));
  return *entries_.back().stream;
}

void OutputSet::stage(const std::string& file_name, const std::string& contents) {
  if (in_memory_) {
    Entry e;
    e.memory = std::make_unique<MemoryOutput>();
    e.memory->file_name = file_name;
    e.memory->text = contents;
    entries_.push_back(std::move(e));
    return;
  }
  if (dir_.empty()) return;
  Entry e;
  e.final_path = dir_ / file_name;
  e.tmp = temporary_beside(e.final_path);
  e.slot = track(e.tmp);
  std::ofstream out(e.tmp, std::ios::binary | std::ios::trunc);
  out << contents;
  out.flush();
  const bool ok = static_cast<bool>(out);
  entries_.push_back(std::move(e));
  if (!ok) throw std::runtime_error("cannot write " + entries_.back().tmp.string());
}

std::vector<std::filesystem::path> OutputSet::commit() {
  if (in_memory_) return {};  // kept for take_memory()
  for (auto& e : entries_)
    if (e.stream) e.stream->close();
  std::vector<std::filesystem::path> done;
  for (auto& e : entries_) {
    if (e.tmp.empty()) continue;  // discarded
    std::error_code ec;
    std::filesystem::rename(e.tmp, e.final_path, ec);
    if (ec)
      throw std::runtime_error("cannot rename " + e.tmp.string() + " to " + e.final_path.string() +
                               ": " + ec.message());
    untrack(e.slot);
    e.slot = -1;
    done.push_back(e.final_path);
  }
  entries_.clear();
  return done;
}

std::vector<MemoryOutput> OutputSet::take_memory() {
  std::vector<MemoryOutput> out;
  for (auto& e : entries_) {
    if (!e.memory) continue;
    if (e.stream) {
      e.stream->pack();
      e.memory->rows = e.stream->rows();
    }
    out.push_back(std::move(*e.memory));
  }
  entries_.clear();
  return out;
}

std::string to_csv(const Table& table) {
  std::string out;
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    if (i) out += ',';
    out += table.columns[i];
  }
  out += '\n';
  char buf[32];
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      const int n = std::snprintf(buf, sizeof buf, "%.17g", row[i]);
      out.append(buf, static_cast<std::size_t>(n));
    }
    out += '\n';
  }
  return out;
}

Table read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path.string(), 0, "", "cannot be read");
  Table t;
  t.name = path.stem().string();
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const auto comma = line.find(',', start);
      cells.push_back(
          line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (n == 1) {
      t.columns = std::move(cells);
      continue;
    }
    if (cells.size() != t.columns.size())
      throw ScenarioError(path.string(), static_cast<int>(n), "",
                          "expected " + std::to_string(t.columns.size()) + " values");
    std::vector<double> row;
    row.reserve(cells.size());
    for (const auto& c : cells) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0')
        throw ScenarioError(path.string(), static_cast<int>(n), "", "'" + c + "' is not a number");
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& contents) {
  AtomicFileSet set;
  set.stage(path, contents);
  set.commit();
}

}  // namespace rtmanip::io
