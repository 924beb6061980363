// A minimal JSON writer for stats output: objects, arrays, numbers, strings,
// booleans. Non-finite numbers are written as null.
//
//   JsonWriter j;
//   j.BeginObject();
//   j.Member("vertices", 12);
//   j.ArrayMember("grid", std::vector<int64_t>{64, 64});
//   j.EndObject();
//   std::string text = j.str();
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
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
  // A value that is already JSON text (another writer's str()), as is.
  void Raw(std::string_view json);
  // A value written as bool, integer, floating point or string according to
  // its type.
  template <class T>
  void Value(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      Bool(v);
    } else if constexpr (std::is_integral_v<T>) {
      Int(static_cast<int64_t>(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      Double(static_cast<double>(v));
    } else {
      String(v);
    }
  }
  // An object member: the key, then the value.
  template <class T>
  void Member(std::string_view key, const T& v) {
    Key(key);
    Value(v);
  }
  // An object member whose value is an array of the elements of `values`.
  template <class Container>
  void ArrayMember(std::string_view key, const Container& values) {
    Key(key);
    BeginArray();
    for (const auto& v : values) Value(v);
    EndArray();
  }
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
