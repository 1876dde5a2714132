// scene_view.cpp: picks the scene view's renderer (scene_view.h).
#include "scene_view.h"

#ifdef POND_HAVE_GL
#include "gl/gl_backend.h"
#endif

namespace pond {

rgb8_image render_scene_view(backend& b, const frame& f, const scene& s, const camera_desc& c,
                             view_size size, const display_desc& d) {
#ifdef POND_HAVE_GL
    if (auto* gl = dynamic_cast<gl_backend*>(&b)) return gl->render_scene_view(f, s, c, size, d);
#endif
    (void)b;
    return render_scene_view_cpu(f, s, c, size, d);
}

} // namespace pond
