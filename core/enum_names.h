// Parsing an enum by the names its Name() function gives, one helper for every variant enum.
#pragma once

#include <initializer_list>
#include <string>

namespace sdslam {

template <typename E>
bool ParseByName(const std::string& s, std::initializer_list<E> all, const char* (*name)(E),
                 E* out) {
  for (E e : all)
    if (s == name(e)) {
      *out = e;
      return true;
    }
  return false;
}

}  // namespace sdslam
