/* A decoy System32\onnxruntime.dll for windows_player_load.c: Windows ships its own onnxruntime.dll
 * there (of another version). This one offers no API at all, so a swimkit.dll bound to it is seen to
 * refuse models with a message. */
#include <stddef.h>
__declspec(dllexport) const void* OrtGetApiBase(void) { return NULL; }
