/* Windows smoke test of the cross-built swimkit.dll (make unity-plugin-windows, run under Wine): the
 * ABI version, a controller loaded from a file with its domain, a 20-swimmer school stepped for 2 s of
 * 60 Hz frames with every link read back in one call, and one refused call with its message.
 * With a second argument, the same model by a backslash path (sub\dd.onnx): its domain sidecar must be
 * found beside it. Prints one line per check; exit 0 only when all pass.
 * Usage: windows_smoke.exe model.onnx [dir\model.onnx] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "swimkit/swimkit.h"

static int failures = 0;
static void check(int ok, const char* what) {
  printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) failures++;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: windows_smoke.exe model.onnx\n");
    return 2;
  }
  check(swk_api_version() == SWK_API_VERSION, "api version");
  swk_controller* c = NULL;
  swk_status s = swk_controller_load_file(argv[1], NULL, &c);
  if (s != SWK_OK) printf("     %s\n", swk_last_error_message());
  check(s == SWK_OK, "controller loads from a file with its domain");
  if (s != SWK_OK) return 1;
  swk_controller_info info;
  check(swk_controller_get_info(c, &info) == SWK_OK && info.has_domain && info.link_count > 1, "controller info");
  if (argc >= 3) {
    swk_controller* b = NULL;
    swk_controller_info bi;
    s = swk_controller_load_file(argv[2], NULL, &b);
    if (s != SWK_OK) printf("     %s\n", swk_last_error_message());
    check(s == SWK_OK && swk_controller_get_info(b, &bi) == SWK_OK && bi.has_domain,
          "a backslash path finds the domain beside the model");
    if (b) swk_controller_release(b);
  }
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_school_params p = swk_school_params_default();
  swk_id school = 0;
  swk_school_create(w, &p, &school);
  for (int i = 0; i < 20; i++) {
    swk_swimmer_desc d = {{(float)(i % 5) * 0.45f, (float)(i / 5) * 0.45f, 0.f}, NULL, 0, NULL, 0};
    swk_id id = 0;
    swk_world_add_swimmer(w, c, &d, &id);
    swk_school_add_member(w, school, id);
  }
  swk_school_set_goal(w, school, 5.f, 1.f);
  int stepped = 1;
  for (int i = 0; i < 120; i++) stepped &= swk_world_step(w, 1.f / 60.f) == SWK_OK;
  check(stepped, "120 steps");
  size_t n = 0;
  swk_world_get_links(w, NULL, 0, &n);
  swk_transform2* links = (swk_transform2*)malloc(n * sizeof(swk_transform2));
  int finite = swk_world_get_links(w, links, n, &n) == SWK_OK && n == 20 * info.link_count;
  float mean_x = 0.f;
  for (size_t i = 0; i < n; i++) finite &= isfinite(links[i].x) && isfinite(links[i].angle);
  for (size_t i = 0; i < n; i += info.link_count) mean_x += links[i].x / 20.f;
  check(finite, "batched links: every swimmer's, finite");
  check(mean_x > 0.9f + 0.3f, "the school moved toward its goal");
  free(links);
  s = swk_world_step(w, -1.f);
  check(s == SWK_INVALID_ARGUMENT && swk_last_error_message()[0] != '\0', "a bad dt is refused with a message");
  printf("     message: %s\n", swk_last_error_message());
  swk_world_release(w);
  swk_controller_release(c);
  printf("%d failed\n", failures);
  return failures == 0 ? 0 : 1;
}
