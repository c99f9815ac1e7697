#pragma once
// Output files. Every file is written to a temporary name in the same directory and then
// renamed, so a reader never sees a half-written file and an interrupted run leaves none.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace rtmanip::io {

/// A time series or any numeric table. Column names carry their units, e.g. "theta_rad".
struct Table {
  std::string name;  ///< used in the file name
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  void add_row(std::vector<double> row) { rows.push_back(std::move(row)); }
};

/// A group of files committed together: stage() writes each to a temporary file, commit()
/// renames them all into place; if commit() is never reached the temporaries are removed.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();
  /// Writes `contents` to a temporary beside `path`. Throws std::runtime_error on failure.
  void stage(const std::filesystem::path& path, const std::string& contents);
  /// Renames every staged file into place, in staging order. Returns the final paths.
  std::vector<std::filesystem::path> commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // tmp, final
};

/// A CSV file written row by row while a computation runs (so memory does not grow with
/// its length), to a temporary file that only OutputSet::commit() renames into place.
class CsvStream {
 public:
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;
  ~CsvStream();
  /// One row: the numbers with 17 significant digits, as to_csv().
  void write_row(const double* values, std::size_t n);
  [[nodiscard]] long rows() const noexcept { return rows_; }
  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
  /// The number of rows the caller expects: an in-memory stream sets its storage aside
  /// once instead of growing it row by row; a file stream ignores it.
  void expect_rows(long rows);

 private:
  friend class OutputSet;
  CsvStream(const std::filesystem::path& tmp, std::vector<std::string> columns);
  /// In memory: every row kept in `values`, column by column (each column a block of
  /// capacity_ values), nothing written.
  CsvStream(std::vector<std::string> columns, std::vector<double>* values);
  void close();  ///< flushes and closes; throws std::runtime_error on a write error
  /// In memory: room for `rows` rows, the columns moved to their new blocks.
  void reserve_rows(long rows);
  /// In memory: the columns packed to rows() values each (values holds rows * columns).
  void pack();
  std::filesystem::path tmp_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::vector<double>* memory_ = nullptr;
  long capacity_ = 0;  ///< in memory: the rows each column's block holds
  long rows_ = 0;
};

/// What an in-memory OutputSet kept of one output: a streamed table (columns and values
/// column by column, the numbers the CSV file would hold) or a staged file's text.
struct MemoryOutput {
  std::string file_name;
  std::vector<std::string> columns;  ///< empty for a staged file
  std::vector<double> values;        ///< columns.size() * rows: column c at c * rows
  long rows = 0;
  std::string text;  ///< a staged file's contents
};

/// The outputs of one command: streamed CSV files and small staged ones, all written to
/// temporary files in the output directory and renamed together by commit(). Whatever is
/// not committed (an exception, an early return) is removed by the destructor, and by
/// SIGINT/SIGTERM once install_cleanup_handlers() has run.
class OutputSet {
 public:
  /// An empty directory makes a discarding set: streams count rows and write nothing.
  explicit OutputSet(std::filesystem::path directory);
  /// An in-memory set: streams keep their rows and staged files their text (in_memory()),
  /// no file is written. Memory then grows with the run's length.
  struct InMemory {};
  explicit OutputSet(InMemory);
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();
  /// Opens `file_name` (in the directory) for streaming, with its header row written.
  CsvStream& stream(const std::string& file_name, std::vector<std::string> columns);
  /// Writes a small file in one piece (to its temporary).
  void stage(const std::string& file_name, const std::string& contents);
  /// Renames every file into place, in the order opened. Returns the final paths.
  std::vector<std::filesystem::path> commit();
  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return dir_; }
  /// An in-memory set: what was streamed and staged, in the order opened (moved out).
  [[nodiscard]] std::vector<MemoryOutput> take_memory();

 private:
  struct Entry {
    std::filesystem::path tmp, final_path;
    std::unique_ptr<CsvStream> stream;     ///< null for a staged file
    int slot = -1;                         ///< in the signal-cleanup table
    std::unique_ptr<MemoryOutput> memory;  ///< an in-memory set's copy
  };
  std::filesystem::path dir_;
  bool in_memory_ = false;
  std::vector<Entry> entries_;
};

/// Checks, before anything runs, that `directory` can receive outputs: it is created if
/// missing; an existing non-directory, or one that cannot be created or written, throws
/// std::invalid_argument with the reason.
void prepare_output_directory(const std::filesystem::path& directory);

/// Removes the temporary files of every live OutputSet on SIGINT and SIGTERM, then exits
/// with 128 + the signal number. Call once from main().
void install_cleanup_handlers();

/// CSV text: a header row, then one row per line, numbers with 17 significant digits.
[[nodiscard]] std::string to_csv(const Table& table);

/// Reads a CSV written by to_csv() or CsvStream (a header row, then numbers). Throws
/// ScenarioError (io/scenario.hpp) with the file and line on anything else: a file that
/// cannot be read, a row of another length, a cell that is no number.
[[nodiscard]] Table read_csv(const std::filesystem::path& path);

/// Writes one file atomically (temporary file, then rename).
void write_file_atomic(const std::filesystem::path& path, const std::string& contents);

}  // namespace rtmanip::io
