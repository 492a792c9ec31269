#include "transport/key_expr_filter.h"

#include <cstring>
#include <string>
#include <utility>

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include "transport/reply_filter.h"
#include "transport/topics.h"

namespace parasim::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Fast DDS 2.9's filter interfaces have no virtual destructor; both classes are final and
// deleted only as themselves (delete_content_filter casts back, the factory is never deleted).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

class KeyExprFilter final : public dds::IContentFilter {
 public:
  KeyExprFilter(KeyExpr pattern, std::string_view stream)
      : pattern_(std::move(pattern)), stream_(stream) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                const GUID_t& /*reader_guid*/) const override {
    // A dispose or an unregistration is filtered too, and carries no sample to read the ids
    // from: let it through (the reader ignores one for an instance it never had), or a reader
    // of a deleted session would never learn that it is gone.
    std::string_view server_id, session_id;
    if (!LeadingStrings(payload.data, payload.length, &server_id, &session_id)) return true;
    return MatchesSessionKey(pattern_, server_id, session_id, stream_);
  }

  void set_pattern(KeyExpr pattern) { pattern_ = std::move(pattern); }

 private:
  KeyExpr pattern_;
  std::string_view stream_;  // one of the constants of common/key_expr.h
};

// A parameter as DDS-SQL writes a string ('...') or bare.
std::string Unquote(const char* parameter) {
  std::string value = parameter == nullptr ? std::string() : std::string(parameter);
  if (value.size() >= 2 && value.front() == '\'' && value.back() == '\'') {
    value = value.substr(1, value.size() - 2);
  }
  return value;
}

class Factory final : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* /*filter_class_name*/, const char* type_name,
                                     const dds::TopicDataType* /*data_type*/,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     dds::IContentFilter*& filter_instance) override {
    // A null expression updates the parameters of an existing filter.
    if (filter_expression != nullptr &&
        std::strcmp(filter_expression, kKeyExprFilterExpression) != 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    const std::string_view stream = StreamOfTypeName(type_name == nullptr ? "" : type_name);
    if (stream.empty() || filter_parameters.length() != 1) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    StatusOr<KeyExpr> pattern = KeyExpr::Parse(Unquote(filter_parameters[0]));
    if (!pattern.ok()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (filter_instance == nullptr) {
      filter_instance = new KeyExprFilter(std::move(pattern).value(), stream);
    } else {
      static_cast<KeyExprFilter*>(filter_instance)->set_pattern(std::move(pattern).value());
    }
    return ReturnCode_t::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char* /*filter_class_name*/,
                                     dds::IContentFilter* filter_instance) override {
    delete static_cast<KeyExprFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

#pragma GCC diagnostic pop

}  // namespace

bool SampleKeyMatches(const std::uint8_t* data, std::size_t size, const KeyExpr& pattern,
                      std::string_view stream) {
  std::string_view server_id, session_id;
  if (!LeadingStrings(data, size, &server_id, &session_id)) return false;
  return MatchesSessionKey(pattern, server_id, session_id, stream);
}

std::string_view StreamOfTypeName(std::string_view type_name) {
  for (const TopicSpec& spec : kAllTopics) {
    if (spec.per_session && spec.type_name == type_name) return spec.stream;
  }
  return {};
}

dds::IContentFilterFactory& KeyExprFilterFactory() {
  static Factory* const factory = new Factory();  // never destroyed: see the header
  return *factory;
}

}  // namespace parasim::transport
