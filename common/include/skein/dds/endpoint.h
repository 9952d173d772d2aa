#pragma once
/// @file
/// Typed DDS writer and reader (RAII). The reader takes samples on the owning thread, straight from
/// Fast DDS's history (KEEP_LAST depth per key: a bounded queue that keeps the newest samples of
/// each instance); middleware callbacks only count statuses. Writes the middleware refuses are
/// counted and logged (throttled).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "skein/cli/log.h"
#include "skein/dds/participant.h"

namespace skein::dds {

/// Writes samples of type T (PubSub is the fastddsgen-generated TopicDataType).
template <class PubSub, class T>
class Writer {
 public:
  Writer(Participant& p, const std::string& topic, const eprosima::fastdds::dds::DataWriterQos& qos)
      : participant_(p), topic_(topic) {
    auto* t = p.GetTopic(topic, eprosima::fastdds::dds::TypeSupport(new PubSub()));
    writer_ = p.publisher()->create_datawriter(
        t, qos, &listener_, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw std::runtime_error("cannot create DDS writer on " + topic);
  }
  ~Writer() {
    writer_->set_listener(nullptr);  // no status callback into a listener being destroyed
    participant_.publisher()->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// @returns false if the middleware refused the sample (e.g. resource limits, a full reliable
  /// history); a refusal is counted and logged, never silent.
  bool Write(const T& sample) {
    participant_.RethrowCallbackError();
    if (writer_->write(const_cast<T*>(&sample))) return true;
    ++refused_;
    cli::LogThrottled(refusal_log_, cli::LogLevel::warn,
                      "DDS refused a sample on {} ({} refused so far)", topic_, refused_);
    return false;
  }
  /// Waits until every matched reader has acknowledged every sample written (reliable), or
  /// `timeout`. A process calls it before it exits: deleting the writer drops what is still on its
  /// way, and a recorder that lags behind a fast run would lose the last samples.
  /// @returns true if all were acknowledged.
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) {
    const double s = std::chrono::duration<double>(timeout).count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(s)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  /// Readers currently matched.
  int matched() const { return listener_.matched.load(); }
  /// Samples the middleware refused so far.
  std::uint64_t refused() const { return refused_; }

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
  std::string topic_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::uint64_t refused_ = 0;
  cli::LogThrottle refusal_log_;
};

/// One received sample and the participant name of the process whose writer sent it (a view into
/// the participant's interned names: valid while the participant lives).
template <class T>
struct Received {
  T data;
  std::string_view writer;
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

/// Wakes the one thread that waits on several readers (StateReaders): each reader's middleware
/// callback notifies it when data arrives.
class DataNotifier {
 public:
  void Notify() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    cv_.notify_one();
  }
  /// Waits until data arrived since the last call, or `timeout`. @returns true if it did.
  bool Wait(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool arrived = cv_.wait_for(lock, timeout, [&] { return pending_; });
    pending_ = false;
    return arrived;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

/// Reads samples of type T, optionally through a ContentFilteredTopic, and tells `notifier` (if
/// any) when data arrives. Not thread-safe: one owning thread takes and waits.
template <class PubSub, class T>
class Reader {
 public:
  Reader(Participant& p, const std::string& topic, const eprosima::fastdds::dds::DataReaderQos& qos,
         const ContentFilter& filter = {}, DataNotifier* notifier = nullptr)
      : participant_(p) {
    listener_.notifier = notifier;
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
    fdds::StatusMask mask = fdds::StatusMask::requested_deadline_missed();
    mask << fdds::StatusMask::subscription_matched();
    if (notifier != nullptr) mask << fdds::StatusMask::data_available();
    reader_ = p.subscriber()->create_datareader(desc, qos, &listener_, mask);
    if (reader_ == nullptr) throw std::runtime_error("cannot create DDS reader on " + topic);
  }
  ~Reader() {
    reader_->set_listener(nullptr);  // no status callback into a listener being destroyed
    participant_.subscriber()->delete_datareader(reader_);
    if (filtered_ != nullptr) participant_.get()->delete_contentfilteredtopic(filtered_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes every sample available and calls fn(const Received<T>&) on each, in the order the
  /// middleware returns them. The sample is deserialised into a buffer of the reader, so no
  /// allocation happens for types without sequences. @returns the number of samples taken.
  template <class F>
  std::size_t TakeEach(F&& fn) {
    namespace fdds = eprosima::fastdds::dds;
    participant_.RethrowCallbackError();
    std::size_t n = 0;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&scratch_.data, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      scratch_.writer = participant_.WriterName(info);
      scratch_.source_timestamp_ns = info.source_timestamp.to_ns();
      scratch_.reception_timestamp_ns = info.reception_timestamp.to_ns();
      fn(static_cast<const Received<T>&>(scratch_));
      ++n;
    }
    return n;
  }
  /// Takes every sample available, as copies.
  std::vector<Received<T>> Take() {
    std::vector<Received<T>> out;
    TakeEach([&](const Received<T>& r) { out.push_back(r); });
    return out;
  }
  /// Waits until an unread sample is available or `timeout` passes. @returns true if one is.
  bool Wait(std::chrono::nanoseconds timeout) {
    participant_.RethrowCallbackError();
    const double s = std::chrono::duration<double>(timeout).count();
    return reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(s));
  }
  std::uint64_t deadline_misses() const { return listener_.deadline_misses.load(); }
  int matched() const { return listener_.matched.load(); }
  const Participant& participant() const { return participant_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    void on_data_available(eprosima::fastdds::dds::DataReader*) override {
      if (notifier != nullptr) notifier->Notify();
    }
    void on_requested_deadline_missed(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override {
      deadline_misses.fetch_add(1);
    }
    void on_subscription_matched(
        eprosima::fastdds::dds::DataReader*,
        const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      matched.store(s.current_count);
    }
    std::atomic<std::uint64_t> deadline_misses{0};
    std::atomic<int> matched{0};
    DataNotifier* notifier = nullptr;
  };

  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::ContentFilteredTopic* filtered_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  Received<T> scratch_;
};

}  // namespace skein::dds
