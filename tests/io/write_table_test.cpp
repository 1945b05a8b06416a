// SPDX-License-Identifier: MPL-2.0
// placeholder, filled in by the foundation work
