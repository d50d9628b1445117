#pragma once
// Text for the topics' bounded string fields.
#include <cstddef>
#include <string>

namespace skein::dds {

// The longest start of `text` of at most max_bytes that does not cut a UTF-8 character: what a
// writer puts in a bounded string field (string<64>, string<128>), so that checkStatus and the
// JSON writers take it.
std::string utf8Prefix(const std::string& text, std::size_t max_bytes);

}  // namespace skein::dds
