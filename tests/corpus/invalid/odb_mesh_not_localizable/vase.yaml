object: vase
class: _mug
doc: A mug-like vase modelled as a mesh.
geometry: {mesh: {file: vase.obj}}
