# expect: no_containers.yaml:3:13: 'containers' must be a non-empty list
domain_id: 1
containers: []
