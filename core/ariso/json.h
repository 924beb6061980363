// A minimal JSON writer for stats output: objects, arrays, numbers, strings,
// booleans. Non-finite numbers are written as null.
//
//   JsonWriter j;
//   j.BeginObject();
//   j.Key("vertices"); j.Int(12);
//   j.Key("grid"); j.BeginArray(); j.Int(64); j.Int(64); j.EndArray();
//   j.EndObject();
//   std::string text = j.str();
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ariso {

class JsonWriter {
 public:
  void BeginObject() { Open('{'); }
  void EndObject() { Close('}'); }
  void BeginArray() { Open('['); }
  void EndArray() { Close(']'); }
  void Key(std::string_view key);
  void Int(int64_t v);
  void Double(double v);
  void Bool(bool v);
  void String(std::string_view v);
  void Null();
  const std::string& str() const { return out_; }

 private:
  void Open(char c);
  void Close(char c);
  void Separate();
  void Quoted(std::string_view v);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

}  // namespace ariso
