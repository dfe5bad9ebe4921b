//! Tone mapping: from the linear radiance a path tracer computes to values a display can show.
