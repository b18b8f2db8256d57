#include "nudge/mcap/recorder.hpp"

#include <chrono>

namespace nudge::mcap {

Recorder::Recorder(const std::filesystem::path& path, std::vector<RecordChannel> channels, RecorderOptions options)
    : channels_(std::move(channels)),
      options_(std::move(options)),
      writer_(path, options_.writer),
      ring_(options_.ring_capacity) {
  if (channels_.empty()) throw std::invalid_argument("recorder: no channel to record");
  if (options_.ring_capacity < 2) throw std::invalid_argument("recorder: ring_capacity must be >= 2");
  std::map<std::string, std::uint16_t> schema_ids;
  for (const auto& c : channels_) {
    if (!c.encode) throw std::invalid_argument("recorder: channel " + c.topic + " has no encoder");
    std::uint16_t schema = 0;
    if (!c.schema_name.empty()) {
      const std::string key = c.schema_name + '\n' + c.schema_encoding + '\n' + c.schema_data;
      auto it = schema_ids.find(key);
      if (it == schema_ids.end())
        it = schema_ids.emplace(key, writer_.add_schema(c.schema_name, c.schema_encoding, c.schema_data)).first;
      schema = it->second;
    }
    channel_ids_.push_back(writer_.add_channel(schema, c.topic, c.message_encoding, c.metadata));
  }
  buffer_.reserve(4096);
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  if (!closed_) {
    try {
      close();
    } catch (...) {
    }
  }
}

void Recorder::write_one(const TickRecord& r) {
  if (have_last_ && r.tick > last_tick_ + 1) {
    ++tick_gaps_;
    missing_ticks_ += r.tick - last_tick_ - 1;
  }
  have_last_ = true;
  last_tick_ = r.tick;
  const auto t = static_cast<std::uint64_t>(r.t_ns + options_.time_offset_ns);
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    buffer_.clear();
    if (!channels_[i].encode(r, buffer_)) continue;
    writer_.write_message(channel_ids_[i], t, t, buffer_);
  }
  written_.fetch_add(1, std::memory_order_relaxed);
}

bool Recorder::push_waiting(const TickRecord& r, std::chrono::nanoseconds max_stall) {
  using Clock = std::chrono::steady_clock;
  if (stalled_.load(std::memory_order_relaxed)) return false;
  std::uint64_t written_seen = written();
  auto progress_at = Clock::now();
  // size() is exact enough from the producer: the consumer only ever makes room.
  while (ring_.size() >= ring_.capacity()) {
    if (failed()) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    const std::uint64_t w = written();
    const auto now = Clock::now();
    if (w != written_seen) {
      written_seen = w;
      progress_at = now;
    } else if (now - progress_at > max_stall) {
      stall_error_ = "stalled: no record written for " +
                     std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(max_stall).count()) +
                     " ms with the ring full (" + std::to_string(ring_.size()) + " of " +
                     std::to_string(ring_.capacity()) + " records, " + std::to_string(w) + " written)";
      stalled_.store(true, std::memory_order_release);
      late_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  return push(r);
}

void Recorder::run() noexcept {
  TickRecord r;
  for (;;) {
    bool any = false;
    while (ring_.pop(r)) {
      any = true;
      if (failed_.load(std::memory_order_relaxed)) {
        ++not_written_;
        continue;
      }
      try {
        write_one(r);
      } catch (const std::exception& e) {
        error_ = e.what();
        ++not_written_;
        failed_.store(true, std::memory_order_release);
      }
    }
    if (!any) {
      if (stop_.load(std::memory_order_acquire)) {
        if (!ring_.pop(r)) return;  // nothing pushed after the stop was seen
        // A record raced in: handle it on the next pass.
        if (failed_.load(std::memory_order_relaxed)) {
          ++not_written_;
        } else {
          try {
            write_one(r);
          } catch (const std::exception& e) {
            error_ = e.what();
            ++not_written_;
            failed_.store(true, std::memory_order_release);
          }
        }
        continue;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
}

RecorderReport Recorder::close() {
  if (closed_) throw std::logic_error("recorder: close() called twice");
  closed_ = true;
  accepting_.store(false, std::memory_order_relaxed);
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  // The thread has finished: this thread is now the ring's only consumer. Anything still in
  // it was pushed after the last drain (a producer that kept going): counted, not lost
  // silently.
  TickRecord r;
  while (ring_.pop(r)) late_.fetch_add(1, std::memory_order_relaxed);

  report_.pushed = pushed_.load();
  report_.dropped = dropped();
  report_.written = written_.load();
  report_.tick_gaps = tick_gaps_;
  report_.missing_ticks = missing_ticks_;
  if (!failed_.load()) {
    try {
      report_.writer = writer_.close();
    } catch (const std::exception& e) {
      error_ = e.what();
      failed_.store(true);
    }
  }
  report_.writer.message_count = writer_.stats().message_count;
  if (stalled_.load() && !failed_.load()) {
    error_ = stall_error_;
    failed_.store(true);
  }
  if (failed_.load())
    throw WriteError("recorder: " + error_ + "; " + std::to_string(not_written_) + " records not written, " +
                     std::to_string(report_.dropped) + " dropped; the recording is incomplete");
  return report_;
}

}  // namespace nudge::mcap
