/* Shared by linux_player_load.c and windows_player_load.c: the plugin's functions looked up by name
 * (dlsym / GetProcAddress), and one run through them: a controller from a file with its domain, one
 * swimmer, 30 frames at 60 Hz. */
#ifndef SWK_PLAYER_RUN_H
#define SWK_PLAYER_RUN_H
#include <stdio.h>

#include "swimkit/swimkit.h"

typedef struct {
  uint32_t (*api_version)(void);
  const char* (*last_error)(void);
  swk_status (*load_file)(const char*, const swk_controller_options*, swk_controller**);
  void (*controller_release)(swk_controller*);
  swk_status (*world_create)(swk_world**);
  swk_status (*add_swimmer)(swk_world*, swk_controller*, const swk_swimmer_desc*, swk_id*);
  swk_status (*step)(swk_world*, float);
  void (*world_release)(swk_world*);
} player_fns;

/* lookup(lib, name) -> the function's address, or NULL. 0 when every function was found. */
#define PLAYER_FNS_LOOKUP(f, lookup, lib)                                                            \
  ((*(void**)&(f).api_version = (void*)lookup(lib, "swk_api_version")),                             \
   (*(void**)&(f).last_error = (void*)lookup(lib, "swk_last_error_message")),                       \
   (*(void**)&(f).load_file = (void*)lookup(lib, "swk_controller_load_file")),                      \
   (*(void**)&(f).controller_release = (void*)lookup(lib, "swk_controller_release")),               \
   (*(void**)&(f).world_create = (void*)lookup(lib, "swk_world_create")),                           \
   (*(void**)&(f).add_swimmer = (void*)lookup(lib, "swk_world_add_swimmer")),                       \
   (*(void**)&(f).step = (void*)lookup(lib, "swk_world_step")),                                     \
   (*(void**)&(f).world_release = (void*)lookup(lib, "swk_world_release")),                         \
   !((f).api_version && (f).last_error && (f).load_file && (f).controller_release && (f).world_create && \
     (f).add_swimmer && (f).step && (f).world_release))

/* A controller from model (its domain beside it), one swimmer, 30 frames. 1 when all of it worked;
 * otherwise prints the runtime's message. */
static int player_run(const player_fns* f, const char* model) {
  swk_controller* c = NULL;
  if (f->load_file(model, NULL, &c) != SWK_OK) {
    printf("     controller: %s\n", f->last_error());
    return 0;
  }
  swk_world* w = NULL;
  f->world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  int ok = f->add_swimmer(w, c, &d, &id) == SWK_OK;
  for (int i = 0; i < 30; i++) ok &= f->step(w, 1.f / 60.f) == SWK_OK;
  if (!ok) printf("     stepping: %s\n", f->last_error());
  f->world_release(w);
  f->controller_release(c);
  return ok;
}
#endif
