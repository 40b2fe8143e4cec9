// The executable of one node: DR_NODE_MAIN (set per executable in CMakeLists.txt) is the node's
// run function in the node library (src/nodes/<name>_node.cpp), the same class the nodelet loads.
namespace dr {
int DR_NODE_MAIN(int argc, char** argv);
}
int main(int argc, char** argv) { return dr::DR_NODE_MAIN(argc, argv); }
