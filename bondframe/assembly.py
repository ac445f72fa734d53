"""Generic sparse assembly of a batch of two-node element matrices (SPEC 2).

Knows nothing about beams: it takes (m, 2d, 2d) element matrices in global
axes and the (m, 2) node connectivity, and returns the block-sparse (BSR)
global matrix with d × d node blocks, Σ_e T_eᵀ K_e T_e.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def assemble_node_blocks(element_matrices, bonds, n_nodes):
    """Scatter element matrices into a symmetric BSR matrix of (n d) × (n d).

    Vectorised over all elements: the four d × d blocks of every element are
    sorted by (row node, column node) and equal positions are summed with
    ``np.add.reduceat``; no Python loop runs over elements.
    """
    element_matrices = np.asarray(element_matrices, float)
    bonds = np.asarray(bonds, np.int64)
    m = bonds.shape[0]
    d = element_matrices.shape[1] // 2
    if m == 0:
        return sp.bsr_matrix((n_nodes * d, n_nodes * d), blocksize=(d, d))
    blocks = element_matrices.reshape(m, 2, d, 2, d).transpose(0, 1, 3, 2, 4)  # (m, 2, 2, d, d)
    a, b = bonds[:, 0], bonds[:, 1]
    rows = np.concatenate([a, a, b, b])
    cols = np.concatenate([a, b, a, b])
    data = np.concatenate([blocks[:, 0, 0], blocks[:, 0, 1], blocks[:, 1, 0], blocks[:, 1, 1]])
    key = rows * n_nodes + cols
    order = np.argsort(key, kind="stable")
    key = key[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    summed = np.add.reduceat(data[order], starts, axis=0)
    unique_key = key[starts]
    block_rows = unique_key // n_nodes
    block_cols = unique_key % n_nodes
    indptr = np.concatenate([[0], np.cumsum(np.bincount(block_rows, minlength=n_nodes))])
    return sp.bsr_matrix((summed, block_cols, indptr), shape=(n_nodes * d, n_nodes * d))


def element_dof_indices(bonds, dofs_per_node):
    """Global DOF numbers (m, 2d) of each element, node-major: node·d + local DOF."""
    bonds = np.asarray(bonds, np.int64)
    offsets = np.arange(dofs_per_node)
    return np.concatenate(
        [bonds[:, :1] * dofs_per_node + offsets, bonds[:, 1:2] * dofs_per_node + offsets], axis=1
    )
