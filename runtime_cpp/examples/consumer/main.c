/* Loads a controller, runs one swimmer for a second, prints its root pose. */
#include <stdio.h>
#include <swimkit/swimkit.h>

int main(int argc, char** argv) {
  if (argc < 2) { fprintf(stderr, "usage: consumer model.onnx\n"); return 2; }
  swk_controller* c = NULL;
  if (swk_controller_load_file(argv[1], NULL, &c) != SWK_OK) {
    fprintf(stderr, "%s\n", swk_last_error_message());
    return 1;
  }
  swk_world* w = NULL;
  swk_world_create(&w);
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  swk_world_add_swimmer(w, c, &d, &id);
  for (int i = 0; i < 30; i++)
    if (swk_world_step(w, 1.f / 30.f) != SWK_OK) { fprintf(stderr, "%s\n", swk_last_error_message()); return 1; }
  swk_pose2 p;
  swk_swimmer_get_root(w, id, &p);
  printf("api %u root %.3f %.3f %.3f\n", swk_api_version(), p.x, p.y, p.heading);
  swk_world_release(w);
  swk_controller_release(c);
  return p.x > 0.f ? 0 : 1;
}
