// The bounding volume hierarchy of the reference: compact float nodes, built in linear time from
// Morton codes. Internal to asb_reference.
//
// Boxes are stored in fp32, rounded outward from the double inputs, so a node's box always holds
// the exact (double) boxes of its items: the tree only culls, it never decides an outcome.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace asb::reference {

// An axis-aligned box in fp32 that contains the double box it was made from.
struct BoxF {
    float lo[3], hi[3];
};
BoxF outward_box(const double lo[3], const double hi[3]);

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

    BoxF root_box{};              // holds every item (when there are items)
    Ref root{};                   // a leaf when there are at most leaf_size items
    std::vector<Node> nodes;      // children always come after their parent
    std::vector<uint32_t> items;  // item (box) indices, in leaf order

    bool empty() const { return items.empty(); }
    // Items sorted by the Morton code of their box centres (ties in index order), split top down
    // at the highest differing code bit. Deterministic for the same boxes.
    void build(std::span<const BoxF> boxes);
};

}  // namespace asb::reference
