// Placeholder so the models library target has a source until its first real one lands.
namespace lvlin {}
