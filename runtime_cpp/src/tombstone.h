// Released handles become tombstones: the object is emptied, marked dead and kept on a list for the
// life of the process. A second release, or any later call on the handle, then reads valid memory and
// fails cleanly instead of touching freed memory; leak checkers see a reachable list, not a leak.
#pragma once
#include <cstdint>
#include <mutex>
#include <new>

namespace swk {

// T has `uint32_t magic` and `T* next_dead`, and a default state that holds no memory.
template <class T>
void tombstone(T* obj, uint32_t dead_magic) {
  static std::mutex mutex;
  static T* head = nullptr;
  obj->~T();
  new (obj) T();
  obj->magic = dead_magic;
  std::lock_guard<std::mutex> lock(mutex);
  obj->next_dead = head;
  head = obj;
}

}  // namespace swk
