#version 330 core
// shadow.frag — nothing to compute: the depth test writes the depth of the back faces
// (front faces are culled, which keeps lit surfaces clear of shadow acne; paper, §5).

void main() {}
