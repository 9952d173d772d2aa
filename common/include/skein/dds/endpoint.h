#pragma once
/// @file
/// Typed DDS writer and reader wrappers (RAII). The reader's listener runs on a middleware thread
/// and only queues samples, with the writer's process name, behind a mutex; the owner's loop takes
/// them. Deadline misses are counted.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "skein/dds/participant.h"

namespace skein::dds {

/// Writes samples of type T (PubSub is the fastddsgen-generated TopicDataType).
template <class PubSub, class T>
class Writer {
 public:
  Writer(Participant& p, const std::string& topic, const eprosima::fastdds::dds::DataWriterQos& qos)
      : participant_(p) {
    auto* t = p.GetTopic(topic, eprosima::fastdds::dds::TypeSupport(new PubSub()));
    writer_ = p.publisher()->create_datawriter(
        t, qos, &listener_, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw std::runtime_error("cannot create DDS writer on " + topic);
  }
  ~Writer() { participant_.publisher()->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// @returns false if the middleware refused the sample (e.g. a full reliable history).
  bool Write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }
  /// Readers currently matched.
  int matched() const { return listener_.matched.load(); }

 private:
  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(
        eprosima::fastdds::dds::DataWriter*,
        const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      matched.store(s.current_count);
    }
    std::atomic<int> matched{0};
  };
  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// One received sample and the participant name of the process whose writer sent it.
template <class T>
struct Received {
  T data;
  std::string writer;
  std::int64_t source_timestamp_ns = 0;  ///< DDS source timestamp
  std::int64_t reception_timestamp_ns = 0;
};

/// A ContentFilteredTopic to read through: an expression, its parameters, and the filter class
/// (empty: Fast DDS's default DDSSQL).
struct ContentFilter {
  std::string expression;
  std::vector<std::string> parameters;
  std::string filter_class;
};

/// Reads samples of type T into a queue, optionally through a ContentFilteredTopic.
template <class PubSub, class T>
class Reader {
 public:
  Reader(Participant& p, const std::string& topic, const eprosima::fastdds::dds::DataReaderQos& qos,
         const ContentFilter& filter = {})
      : participant_(p), listener_(this) {
    namespace fdds = eprosima::fastdds::dds;
    fdds::Topic* t = p.GetTopic(topic, fdds::TypeSupport(new PubSub()));
    fdds::TopicDescription* desc = t;
    if (!filter.expression.empty()) {
      std::string name = topic + "/filtered";
      for (const auto& s : filter.parameters) name += "_" + s;
      filtered_ =
          filter.filter_class.empty()
              ? p.get()->create_contentfilteredtopic(name, t, filter.expression, filter.parameters)
              : p.get()->create_contentfilteredtopic(name, t, filter.expression, filter.parameters,
                                                     filter.filter_class.c_str());
      if (filtered_ == nullptr) {
        throw std::runtime_error("cannot create filter '" + filter.expression + "' on " + topic);
      }
      desc = filtered_;
    }
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::requested_deadline_missed()
         << fdds::StatusMask::subscription_matched();
    reader_ = p.subscriber()->create_datareader(desc, qos, &listener_, mask);
    if (reader_ == nullptr) throw std::runtime_error("cannot create DDS reader on " + topic);
  }
  ~Reader() {
    participant_.subscriber()->delete_datareader(reader_);
    if (filtered_ != nullptr) participant_.get()->delete_contentfilteredtopic(filtered_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes everything queued so far.
  std::vector<Received<T>> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Received<T>> out(std::make_move_iterator(queue_.begin()),
                                 std::make_move_iterator(queue_.end()));
    queue_.clear();
    return out;
  }
  /// Waits until a sample is queued or `timeout` passes. @returns true if data is queued.
  bool Wait(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [this] { return !queue_.empty(); });
  }
  std::uint64_t deadline_misses() const { return deadline_misses_.load(); }
  int matched() const { return matched_.load(); }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    explicit Listener(Reader* r) : owner(r) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      owner->Drain(reader);
    }
    void on_requested_deadline_missed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override {
      owner->deadline_misses_.fetch_add(1);
    }
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      owner->matched_.store(s.current_count);
    }
    Reader* owner;
  };

  void Drain(eprosima::fastdds::dds::DataReader* reader) {
    namespace fdds = eprosima::fastdds::dds;
    // Never let an exception escape into the middleware thread.
    try {
      T sample;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        Received<T> r{sample, participant_.WriterName(info), info.source_timestamp.to_ns(),
                      info.reception_timestamp.to_ns()};
        {
          std::lock_guard<std::mutex> lock(mutex_);
          queue_.push_back(std::move(r));
        }
        cv_.notify_all();
      }
    } catch (...) {
      dropped_by_error_.fetch_add(1);
    }
  }

  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::ContentFilteredTopic* filtered_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Received<T>> queue_;
  std::atomic<std::uint64_t> deadline_misses_{0};
  std::atomic<std::uint64_t> dropped_by_error_{0};
  std::atomic<int> matched_{0};
};

}  // namespace skein::dds
