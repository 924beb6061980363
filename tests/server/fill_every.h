// Test helper: a message with every field set, so that a test over it
// covers fields added later without being edited.
#pragma once

#include <string>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include "absl/strings/str_cat.h"

namespace ariso::testing {

// Sets every field of `m`, recursively, to a value other than its default:
// numbers from the counter k, strings "s<k>", bools true, enums their last
// value; repeated fields get one element.
inline void FillEvery(google::protobuf::Message* m, int& k) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Descriptor* d = m->GetDescriptor();
  const google::protobuf::Reflection* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const bool rep = f->is_repeated();
    ++k;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32: rep ? r->AddInt32(m, f, k) : r->SetInt32(m, f, k); break;
      case FieldDescriptor::CPPTYPE_INT64: rep ? r->AddInt64(m, f, k) : r->SetInt64(m, f, k); break;
      case FieldDescriptor::CPPTYPE_UINT32: rep ? r->AddUInt32(m, f, k) : r->SetUInt32(m, f, k); break;
      case FieldDescriptor::CPPTYPE_UINT64: rep ? r->AddUInt64(m, f, k) : r->SetUInt64(m, f, k); break;
      case FieldDescriptor::CPPTYPE_DOUBLE: rep ? r->AddDouble(m, f, k + 0.5) : r->SetDouble(m, f, k + 0.5); break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        rep ? r->AddFloat(m, f, static_cast<float>(k) + 0.5f) : r->SetFloat(m, f, static_cast<float>(k) + 0.5f);
        break;
      case FieldDescriptor::CPPTYPE_BOOL: rep ? r->AddBool(m, f, true) : r->SetBool(m, f, true); break;
      case FieldDescriptor::CPPTYPE_STRING: {
        const std::string s = absl::StrCat("s", k);
        rep ? r->AddString(m, f, s) : r->SetString(m, f, s);
        break;
      }
      case FieldDescriptor::CPPTYPE_ENUM: {
        const auto* last = f->enum_type()->value(f->enum_type()->value_count() - 1);
        rep ? r->AddEnum(m, f, last) : r->SetEnum(m, f, last);
        break;
      }
      case FieldDescriptor::CPPTYPE_MESSAGE: FillEvery(rep ? r->AddMessage(m, f) : r->MutableMessage(m, f), k); break;
    }
  }
}

}  // namespace ariso::testing
