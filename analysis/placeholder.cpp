// Placeholder so the analysis library target has a source until its first real one lands.
namespace lvlin {}
