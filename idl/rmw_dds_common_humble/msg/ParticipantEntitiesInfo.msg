# All nodes of one participant, published on ros_discovery_info.
Gid gid
NodeEntitiesInfo[] node_entities_info_seq
