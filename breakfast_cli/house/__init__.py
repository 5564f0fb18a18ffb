"""The household as data, strictly validated: catalog, scene, shipped files, shared geometry, a store's household.
May import base only.
"""
