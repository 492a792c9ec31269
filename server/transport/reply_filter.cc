#include "transport/reply_filter.h"

#include <cstring>
#include <string>

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace parasim::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// CDR encapsulation identifiers (RTPS 2.3, 10.2 "Serialized payload representation").
constexpr std::uint8_t kCdrBigEndian = 0x00;
constexpr std::uint8_t kCdrLittleEndian = 0x01;
constexpr std::size_t kEncapsulationSize = 4;

std::uint32_t ReadUint32(const std::uint8_t* p, bool little_endian) {
  if (little_endian) {
    return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
           static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
  }
  return static_cast<std::uint32_t>(p[3]) | static_cast<std::uint32_t>(p[2]) << 8 |
         static_cast<std::uint32_t>(p[1]) << 16 | static_cast<std::uint32_t>(p[0]) << 24;
}

// Fast DDS 2.9's filter interfaces have no virtual destructor; both classes are final and
// deleted only as themselves (delete_content_filter casts back, the factory is never deleted).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

class ClientIdFilter final : public dds::IContentFilter {
 public:
  explicit ClientIdFilter(std::string client_id) : client_id_(std::move(client_id)) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                const GUID_t& /*reader_guid*/) const override {
    return ReplyIsForClient(payload.data, payload.length, client_id_);
  }

  void set_client_id(std::string client_id) { client_id_ = std::move(client_id); }

 private:
  std::string client_id_;
};

// A parameter as DDS-SQL writes a string ('id') or bare.
std::string Unquote(const char* parameter) {
  std::string value = parameter == nullptr ? std::string() : std::string(parameter);
  if (value.size() >= 2 && value.front() == '\'' && value.back() == '\'') {
    value = value.substr(1, value.size() - 2);
  }
  return value;
}

class Factory final : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* /*filter_class_name*/, const char* /*type_name*/,
                                     const dds::TopicDataType* /*data_type*/,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     dds::IContentFilter*& filter_instance) override {
    // A null expression updates the parameters of an existing filter.
    if (filter_expression != nullptr &&
        std::strcmp(filter_expression, kClientIdFilterExpression) != 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (filter_parameters.length() != 1) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    std::string client_id = Unquote(filter_parameters[0]);
    if (client_id.empty()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (filter_instance == nullptr) {
      filter_instance = new ClientIdFilter(std::move(client_id));
    } else {
      static_cast<ClientIdFilter*>(filter_instance)->set_client_id(std::move(client_id));
    }
    return ReturnCode_t::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char* /*filter_class_name*/,
                                     dds::IContentFilter* filter_instance) override {
    delete static_cast<ClientIdFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

#pragma GCC diagnostic pop

}  // namespace

bool LeadingStrings(const std::uint8_t* data, std::size_t size, std::string_view* first,
                    std::string_view* second) {
  if (data == nullptr || size < kEncapsulationSize + 4) return false;
  // Byte 0 is 0 for plain CDR; byte 1 says the byte order.
  if (data[0] != 0x00 || (data[1] != kCdrBigEndian && data[1] != kCdrLittleEndian)) return false;
  const bool little_endian = data[1] == kCdrLittleEndian;
  const std::uint8_t* body = data + kEncapsulationSize;
  const std::size_t body_size = size - kEncapsulationSize;

  // The first string: uint32 length (the terminating NUL included), the characters.
  const std::size_t first_length = ReadUint32(body, little_endian);
  if (first_length == 0 || first_length > body_size - 4) return false;
  // The second starts at the next multiple of 4 (CDR aligns from the end of the header).
  const std::size_t second_at = (4 + first_length + 3) & ~std::size_t{3};
  if (second_at > body_size - 4) return false;
  const std::size_t second_length = ReadUint32(body + second_at, little_endian);
  if (second_length == 0 || second_length > body_size - second_at - 4) return false;
  const char* first_chars = reinterpret_cast<const char*>(body + 4);
  const char* second_chars = reinterpret_cast<const char*>(body + second_at + 4);
  if (first_chars[first_length - 1] != '\0' || second_chars[second_length - 1] != '\0') {
    return false;
  }
  *first = std::string_view(first_chars, first_length - 1);
  *second = std::string_view(second_chars, second_length - 1);
  return true;
}

bool ReplyIsForClient(const std::uint8_t* data, std::size_t size, std::string_view client_id) {
  if (data == nullptr || size < kEncapsulationSize + 4) return false;
  // Byte 0 is 0 for plain CDR; byte 1 says the byte order.
  if (data[0] != 0x00 || (data[1] != kCdrBigEndian && data[1] != kCdrLittleEndian)) return false;
  const bool little_endian = data[1] == kCdrLittleEndian;
  const std::uint8_t* body = data + kEncapsulationSize;
  const std::size_t body_size = size - kEncapsulationSize;

  // request_id: uint32 length (the terminating NUL included), the characters.
  const std::size_t request_id_length = ReadUint32(body, little_endian);
  if (request_id_length > body_size - 4) return false;
  // client_id starts at the next multiple of 4 (CDR aligns from the end of the header).
  const std::size_t client_id_at = (4 + request_id_length + 3) & ~std::size_t{3};
  if (client_id_at > body_size - 4) return false;
  const std::size_t client_id_length = ReadUint32(body + client_id_at, little_endian);
  if (client_id_length == 0 || client_id_length > body_size - client_id_at - 4) return false;
  const char* characters = reinterpret_cast<const char*>(body + client_id_at + 4);
  return client_id_length - 1 == client_id.size() &&
         std::memcmp(characters, client_id.data(), client_id.size()) == 0;
}

dds::IContentFilterFactory& ClientIdFilterFactory() {
  static Factory* const factory = new Factory();  // never destroyed: see the header
  return *factory;
}

}  // namespace parasim::transport
