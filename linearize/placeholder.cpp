// Placeholder so the linearize library target has a source until its first real one lands.
namespace lvlin {}
