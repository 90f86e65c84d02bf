// The bounding volume hierarchy of the reference: compact float nodes, built in linear time from
// Morton codes. Internal to asb_reference.
//
// Boxes are stored in fp32, rounded outward from the double inputs, so a node's box always holds
// the exact (double) boxes of its items: the tree only culls, it never decides an outcome.
#pragma once

#include "reference/box.hpp"

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace asb::reference {

struct Bvh {
    // A reference to a subtree: an interior node (count == 0: nodes[first]) or a leaf (items
    // [first, first + count)).
    // (Trivial, so traversal stacks of it need no initialisation.)
    struct Ref {
        uint32_t first, count;
    };
    // One cache line: the boxes of both children, laid out for testing both at once:
    // box[axis][side][child], side 0 the lo corner and 1 the hi corner.
    struct alignas(64) Node {
        float box[3][2][2];
        Ref child[2];
    };
    static constexpr uint32_t leaf_size = 4;
    // Morton splits give at most 30 levels and equal codes split in halves, so no tree is deeper
    // than 30 + 32: a traversal stack of this many entries never overflows.
    static constexpr int max_depth = 64;

    // Two levels of `nodes` in one: the boxes of the (up to) four subtrees one or two levels
    // below a node, laid out for testing all four at once: box[axis][side][lane]. Under an
    // interior child c its two children are lanes 2c and 2c + 1; a leaf child c is lane 3c and
    // the other lane of its pair is unused (child count `unused_lane`). An interior lane refers
    // to wide[first].
    struct alignas(64) WideNode {
        float box[3][2][4];
        Ref child[4];
    };
    static constexpr uint32_t unused_lane = UINT32_MAX;

    BoxF root_box{};              // holds every item (when there are items)
    Ref root{};                   // a leaf when there are at most leaf_size items
    std::vector<Node> nodes;      // children always come after their parent
    std::vector<uint32_t> items;  // item (box) indices, in leaf order
    // The same tree two levels a node: wide[0] is the root's when root is a node, and children
    // come after their parent. A traversal of `wide` meets the same subtrees with the same boxes
    // as one of `nodes` that tests a node's grandchildren together.
    std::vector<WideNode> wide;

    bool empty() const { return items.empty(); }
    // Items sorted by the Morton code of their box centres (ties in index order), split top down
    // at the highest differing code bit. Deterministic for the same boxes. A rebuild reuses the
    // storage of the last build (the nodes, the items and the build's own buffers below), as a
    // device builds into an acceleration structure and scratch buffer it owns.
    void build(std::span<const BoxF> boxes);

  private:
    void fit_boxes(std::span<const BoxF> boxes);  // the nodes' boxes (a step of build)
    void widen();                                 // fills `wide` from `nodes` (the last step of build)
    std::vector<uint64_t> keys_, sort_buffer_;    // (Morton code << 32 | item)
    std::vector<BoxF> node_box_;
    std::vector<std::pair<uint32_t, uint32_t>> widen_todo_;  // (node, wide node)
};

}  // namespace asb::reference
