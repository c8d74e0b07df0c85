// Threading (docs/batch.md): the whole batch runs inside one tbb::task_arena of T threads, and a
// tbb::global_control caps TBB at T threads process-wide. The pipeline holds at most `jobs`
// tokens, so at most `jobs` scans (with their meshes, normals and labels) are alive at once and
// memory stays flat whatever the number of scans. The TBB kernels' parallel_for (a nested arena
// per call) takes its threads from the same capped pool, so scan-level and kernel-level
// parallelism share T threads instead of multiplying. OpenMP teams are not part of TBB's pool,
// so with --backend openmp each scan's kernels get max(1, T / jobs) threads.
// Stopping (config.stop, raised by SIGINT/SIGTERM): stage 1 takes no new input; stages 2-4 drop
// a scan that has not begun writing (status interrupted; it has no temporary yet); a scan
// already writing completes and is published, so no half-written folder is ever left.
#include "host/batch/run_batch.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "host/batch/progress.hpp"
#include "host/core/atomic_file.hpp"
#include "host/core/error.hpp"
#include "host/core/scan.hpp"
#include "host/dualmap/dual_map_io.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/map_scan.hpp"
#include "host/pipeline/segment_scan.hpp"

namespace dualmap::batch {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// One scan travelling through the pipeline (one token).
struct Job {
  size_t index = 0;
  ScanRecord record;
  std::optional<Scan> scan;
  std::optional<SegmentScanResult> result;  // segment mode
  std::optional<DualMap> map;                // --map
  bool active() const { return record.status == ScanStatus::ok && scan.has_value(); }
};

bool stop_requested(const BatchConfig& c) { return c.stop && c.stop->load(); }

// A scan in flight when the stop came, before its writing began: dropped.
void discard(Job& job) {
  job.record.status = ScanStatus::interrupted;
  job.record.error = job.record.input + ": interrupted before its outputs were written";
  job.scan.reset();
  job.result.reset();
  job.map.reset();
}

void fail(Job& job, const std::string& what) {
  job.record.status = ScanStatus::failed;
  job.record.error = what;
  job.scan.reset();
  job.result.reset();
  job.map.reset();
}

// Runs one stage of a job, turning any exception into a failed record.
template <class F>
void guarded(Job& job, F&& stage) {
  try {
    stage();
  } catch (const Error& e) {
    fail(job, e.what());
  } catch (const std::bad_alloc&) {
    fail(job, job.record.input + ": out of memory");
  } catch (const std::exception& e) {
    fail(job, job.record.input + ": " + e.what());
  }
}

// Moves DIR/.<stem>.tmp into place as DIR/<stem> (replacing an older folder).
void publish(const fs::path& tmp, const fs::path& final_dir) {
  std::error_code ec;
  if (fs::exists(final_dir, ec)) fs::remove_all(final_dir, ec);
  if (ec) throw Error(final_dir.string(), "cannot replace the old output folder: " + ec.message());
  fs::rename(tmp, final_dir, ec);
  if (ec) throw Error(final_dir.string(), "cannot rename the finished outputs into place: " + ec.message());
}

}  // namespace

const std::vector<std::string>& segment_output_files() {
  static const std::vector<std::string> files = segment_scan_files(false);
  return files;
}

std::vector<std::string> expected_outputs(const BatchConfig& config, const SegmentMethod& method) {
  return config.map ? dual_map_files() : segment_scan_files(method.simplifies);
}

bool outputs_complete(const std::string& dir, const std::vector<std::string>& files) {
  std::error_code ec;
  for (const std::string& f : files)
    if (!fs::is_regular_file(fs::path(dir) / f, ec)) return false;
  return true;
}

bool outputs_complete(const std::string& dir) { return outputs_complete(dir, segment_output_files()); }

std::string report_path(const BatchConfig& config) {
  const std::string name =
      config.shard.count > 1 ? "batch.shard-" + std::to_string(config.shard.index) + "-of-" +
                                   std::to_string(config.shard.count) + ".json"
                             : "batch.json";
  return (fs::path(config.out_dir) / name).string();
}

std::vector<ScanRecord> run_batch(const std::vector<BatchInput>& inputs,
                                  const SegmentMethod& method, const BatchConfig& config) {
  if (config.jobs < 1) throw Error("-j", "needs at least 1 scan in flight (got " +
                                             std::to_string(config.jobs) + ")");
  ensure_output_dir(config.out_dir);
  const fs::path out(config.out_dir);
  const std::vector<std::string> expected = expected_outputs(config, method);
  const int threads = thread_count(Exec{Backend::Tbb, config.exec.threads});
  Exec kernel_exec = config.exec;
  if (kernel_exec.backend == Backend::OpenMP)
    kernel_exec.threads = std::max(1, threads / config.jobs);
  else if (kernel_exec.backend != Backend::Serial)
    kernel_exec.threads = threads;

  std::vector<ScanRecord> records(inputs.size());
  std::optional<Progress> progress;
  if (config.progress)
    progress.emplace(config.progress, config.progress_tty, inputs.size(), config.progress_period_s);
  const auto t_batch = Clock::now();
  size_t next = 0;

  tbb::global_control cap(tbb::global_control::max_allowed_parallelism,
                          static_cast<size_t>(std::max(threads, config.jobs)));
  tbb::task_arena arena(std::max(threads, config.jobs));
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<size_t>(config.jobs),
        // 1. Next input (in order); --resume skips complete folders without reading them.
        tbb::make_filter<void, Job*>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& fc) -> Job* {
              if (next >= inputs.size() || stop_requested(config)) {
                fc.stop();  // no new scan after SIGINT / SIGTERM
                return nullptr;
              }
              auto job = std::make_unique<Job>();
              job->index = next;
              const BatchInput& in = inputs[next++];
              job->record.input = in.path;
              job->record.output = (out / in.stem).string();
              if (config.resume && outputs_complete(job->record.output, expected))
                job->record.status = ScanStatus::skipped;
              return job.release();
            }) &
            // 2. Read (parallel: files are independent).
            tbb::make_filter<Job*, Job*>(
                tbb::filter_mode::parallel,
                [&](Job* job) {
                  if (job->record.status != ScanStatus::ok) return job;
                  if (stop_requested(config)) {
                    discard(*job);
                    return job;
                  }
                  guarded(*job, [&] {
                    const auto t0 = Clock::now();
                    job->scan = read_scan(
                        job->record.input,
                        ScanReadOptions{.label_field = {}, .from_3dtk_frame = config.from_3dtk_frame});
                    job->record.stage_ms.emplace_back("read", ms_since(t0));
                    job->record.rows = job->scan->rows;
                    job->record.cols = job->scan->cols;
                  });
                  return job;
                }) &
            // 3. Kernels and host stages: mesh, normals, method, surfel graph, stages 6-7
            //    (or, with --map, the segmentation and a one-scan dual map).
            tbb::make_filter<Job*, Job*>(
                tbb::filter_mode::parallel,
                [&](Job* job) {
                  if (!job->active()) return job;
                  if (stop_requested(config)) {
                    discard(*job);
                    return job;
                  }
                  guarded(*job, [&] {
                    auto& st = job->record.stage_ms;
                    if (config.map) {
                      auto t0 = Clock::now();
                      const Segmentation seg =
                          segment_for_map(kernel_exec, *job->scan, method, config.options);
                      st.emplace_back("segment", ms_since(t0));
                      t0 = Clock::now();
                      job->map.emplace(config.map_options);
                      job->map->add_scan(kernel_exec, *job->scan, seg);
                      job->map->finish();
                      st.emplace_back("map", ms_since(t0));
                      job->record.segments = seg.segment_count();
                      return;
                    }
                    job->result = segment_scan(kernel_exec, *job->scan, method, config.options);
                    const SegmentScanResult& r = *job->result;
                    st.emplace_back("mesh", r.mesh_ms);
                    st.emplace_back("normals", r.normals_ms);
                    st.emplace_back("method", r.method_ms);
                    st.emplace_back("surfel graph", r.graph_ms);
                    if (r.planes) {
                      st.emplace_back("refine", r.planes->refine_ms);
                      st.emplace_back("simplify", r.planes->simplify_ms);
                    }
                    job->record.segments = r.seg.segment_count();
                  });
                  return job;
                }) &
            // 4. Write DIR/.<stem>.tmp/ and rename it to DIR/<stem>/.
            tbb::make_filter<Job*, Job*>(
                tbb::filter_mode::parallel,
                [&](Job* job) {
                  if (!job->active() || !(job->result || job->map)) return job;
                  if (stop_requested(config)) {
                    discard(*job);
                    return job;
                  }
                  const fs::path final_dir(job->record.output);
                  std::string tmp_name(1, '.');  // DIR/.<stem>.tmp
                  tmp_name.append(final_dir.filename().string()).append(".tmp");
                  const fs::path tmp = out / tmp_name;
                  guarded(*job, [&] {
                    const auto t0 = Clock::now();
                    std::error_code ec;
                    fs::remove_all(tmp, ec);  // a leftover of an interrupted run
                    if (job->map)
                      write_dual_map(tmp.string(), *job->map);
                    else
                      write_segment_scan(tmp.string(), *job->scan, *job->result);
                    publish(tmp, final_dir);
                    job->record.stage_ms.emplace_back("write", ms_since(t0));
                  });
                  if (job->record.status == ScanStatus::failed) {
                    std::error_code ec;
                    fs::remove_all(tmp, ec);
                  }
                  job->scan.reset();  // free the big buffers before the serial stage
                  job->result.reset();
                  job->map.reset();
                  return job;
                }) &
            // 5. Record, report failures, advance the progress (serial: one writer).
            tbb::make_filter<Job*, void>(tbb::filter_mode::serial_out_of_order, [&](Job* job) {
              std::unique_ptr<Job> owned(job);
              if (progress && job->record.status == ScanStatus::failed)
                progress->message(("batch: failed, skipped: " + job->record.error).c_str());
              if (progress) progress->scan_done(job->record.status == ScanStatus::failed);
              records[job->index] = std::move(job->record);
            }));
  });
  if (progress) progress->finish();
  for (size_t i = next; i < inputs.size(); ++i) {  // never started (only after a stop)
    records[i].input = inputs[i].path;
    records[i].output = (out / inputs[i].stem).string();
    records[i].status = ScanStatus::interrupted;
    records[i].error = inputs[i].path + ": not started, the batch was interrupted";
  }
  const bool interrupted = count_records(records, 0.0).interrupted > 0;
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_batch).count();
  ReportHeader header;
  header.method = method.name;
  header.mode = config.map ? "map" : "segment";
  header.jobs = config.jobs;
  header.shard_index = config.shard.index;
  header.shard_count = config.shard.count;
  if (interrupted) header.interrupted_by = config.stop_reason();
  write_batch_json(report_path(config), header, records, wall_s);
  return records;
}

}  // namespace dualmap::batch
